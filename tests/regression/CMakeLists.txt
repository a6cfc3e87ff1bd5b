# Pinned numbers: small versions of the README's studies (default run, mnist_sgd,
# offline_vs_online, one chattering point) run through the real CLI and compared bit for
# bit with golden files. A refactor must leave them unchanged (tests/regression/README.md).
# The files hold the numbers of the default build (GCC, Release, COLEARN_ARCH=portable: the
# same code on every x86-64-v3 machine). Another compiler, optimisation level or target
# generates other code, hence other numbers, so there they are not compared.
if(NOT COLEARN_ARCH STREQUAL "portable" OR CMAKE_CXX_FLAGS MATCHES "-march|-mtune|-O"
   OR NOT CMAKE_CXX_COMPILER_ID STREQUAL "GNU" OR NOT CMAKE_BUILD_TYPE STREQUAL "Release")
  message(STATUS "tests/regression: not built: the pinned numbers are those of GCC, Release, COLEARN_ARCH=portable "
                 "(this build: ${CMAKE_CXX_COMPILER_ID}, ${CMAKE_BUILD_TYPE}, COLEARN_ARCH=${COLEARN_ARCH})")
  return()
endif()
colearn_add_test(test_regression SOURCES test_pinned_numbers.cpp)
add_dependencies(test_regression colearn colearn_dataset_idx colearn_dataset_robot_log colearn_learner_sgd
                 colearn_learner_collaborative colearn_plant_ur5e colearn_activation_sigmoid colearn_activation_tanh
                 colearn_activation_leaky_relu colearn_activation_identity)
