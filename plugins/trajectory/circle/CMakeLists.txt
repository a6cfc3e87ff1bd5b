# Trajectory plugin `circle`.
colearn_add_plugin(colearn_trajectory_circle KIND trajectory SOURCES circle.cpp LIBRARIES fmt::fmt)

if(COLEARN_BUILD_TESTS)
  colearn_add_test(test_trajectory_circle SOURCES test_circle.cpp)
  add_dependencies(test_trajectory_circle colearn_trajectory_circle colearn_plant_ur5e)
endif()
