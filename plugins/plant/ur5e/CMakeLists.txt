# Plant plugin `ur5e`: UR5e kinematics with latency, limits and seeded noise.
colearn_add_plugin(colearn_plant_ur5e KIND plant
  SOURCES ur5e_plant.cpp ur5e_kinematics.cpp
  LIBRARIES fmt::fmt)

if(COLEARN_BUILD_TESTS)
  # The kinematics are compiled into the test too, to check the free functions directly;
  # everything else goes through the built plugin and the host's loader.
  colearn_add_test(test_plant_ur5e SOURCES test_ur5e.cpp ur5e_kinematics.cpp)
  add_dependencies(test_plant_ur5e colearn_plant_ur5e)
endif()
