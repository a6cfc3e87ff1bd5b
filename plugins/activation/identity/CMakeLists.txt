colearn_add_plugin(colearn_activation_identity KIND activation SOURCES identity.cpp)

if(COLEARN_BUILD_TESTS)
  colearn_add_test(test_activation_identity SOURCES test_identity.cpp)
  add_dependencies(test_activation_identity colearn_activation_identity)
endif()
