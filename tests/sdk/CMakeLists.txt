# The SDK's own facilities (what plugins link): checkpoint files, and the shared helpers
# (colearn/random.hpp, enum_names.hpp, weight_init.hpp) every plugin and the host use
# instead of copies of their own.
colearn_add_test(test_sdk_checkpoint SOURCES test_checkpoint.cpp)
colearn_add_test(test_sdk SOURCES test_sdk_helpers.cpp)
