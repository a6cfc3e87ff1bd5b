colearn_add_plugin(colearn_activation_leaky_relu KIND activation SOURCES leaky_relu.cpp LIBRARIES fmt::fmt)

if(COLEARN_BUILD_TESTS)
  colearn_add_test(test_activation_leaky_relu SOURCES test_leaky_relu.cpp)
  add_dependencies(test_activation_leaky_relu colearn_activation_leaky_relu)
endif()
