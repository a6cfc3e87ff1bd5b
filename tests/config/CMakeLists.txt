# The experiment configuration system: located YAML, composition, overrides, validation.
colearn_add_test(test_config
  SOURCES test_node.cpp test_compose.cpp test_experiment.cpp test_build_params.cpp)
# build_params builds real activation plugins; they must exist when ctest runs.
foreach(plugin colearn_activation_sigmoid colearn_activation_leaky_relu)
  if(TARGET ${plugin})
    add_dependencies(test_config ${plugin})
  endif()
endforeach()
