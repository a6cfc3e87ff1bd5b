# `colearn validate` and `colearn run` on every file of bad/: both refuse it with exit 2,
# the same message, and run writes nothing.
colearn_add_test(test_refusals SOURCES test_refusals.cpp)
target_compile_definitions(test_refusals PRIVATE COLEARN_REFUSALS_DIR="${CMAKE_CURRENT_SOURCE_DIR}/bad")
add_dependencies(test_refusals colearn colearn_dataset_idx colearn_dataset_robot_log colearn_learner_sgd
                 colearn_learner_collaborative colearn_activation_sigmoid colearn_activation_identity colearn_plant_ur5e)
