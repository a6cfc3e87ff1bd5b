# Trajectory plugin `lissajous`.
colearn_add_plugin(colearn_trajectory_lissajous KIND trajectory SOURCES lissajous.cpp LIBRARIES fmt::fmt)

if(COLEARN_BUILD_TESTS)
  colearn_add_test(test_trajectory_lissajous SOURCES test_lissajous.cpp)
  add_dependencies(test_trajectory_lissajous colearn_trajectory_lissajous colearn_plant_ur5e)
endif()
