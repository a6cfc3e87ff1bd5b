colearn_add_plugin(colearn_activation_tanh KIND activation SOURCES tanh.cpp)

if(COLEARN_BUILD_TESTS)
  colearn_add_test(test_activation_tanh SOURCES test_tanh.cpp)
  add_dependencies(test_activation_tanh colearn_activation_tanh)
endif()
