colearn_add_plugin(colearn_activation_sigmoid KIND activation SOURCES sigmoid.cpp)

if(COLEARN_BUILD_TESTS)
  colearn_add_test(test_activation_sigmoid SOURCES test_sigmoid.cpp)
  add_dependencies(test_activation_sigmoid colearn_activation_sigmoid)
endif()
