# Dataset plugin `robot_log`: Jacobian-learning samples from a robot log CSV.
colearn_add_plugin(colearn_dataset_robot_log KIND dataset SOURCES robot_log.cpp LIBRARIES fmt::fmt)

if(COLEARN_BUILD_TESTS)
  colearn_add_test(test_dataset_robot_log SOURCES test_robot_log.cpp)
  add_dependencies(test_dataset_robot_log colearn_dataset_robot_log)
endif()
