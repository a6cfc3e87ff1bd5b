# Pinned numbers: small versions of the README's studies (default run, mnist_sgd,
# offline_vs_online, one chattering point) run through the real CLI and compared bit for
# bit with golden files. A refactor must leave them unchanged (tests/regression/README.md).
colearn_add_test(test_regression SOURCES test_pinned_numbers.cpp)
add_dependencies(test_regression colearn colearn_dataset_idx colearn_dataset_robot_log colearn_learner_sgd
                 colearn_learner_collaborative colearn_plant_ur5e colearn_activation_sigmoid colearn_activation_tanh
                 colearn_activation_leaky_relu colearn_activation_identity)
