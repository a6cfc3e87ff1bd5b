# The SDK's own facilities (what plugins link): checkpoint files.
colearn_add_test(test_sdk_checkpoint SOURCES test_checkpoint.cpp)
