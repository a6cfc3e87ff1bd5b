# End-to-end tests of the colearn CLI on tiny IDX files the tests write themselves, with the
# real idx dataset and the sgd and collaborative learner plugins.
colearn_add_test(test_cli SOURCES test_cli.cpp)
add_dependencies(test_cli colearn colearn_dataset_idx colearn_learner_sgd colearn_learner_collaborative colearn_activation_sigmoid
                 colearn_activation_identity)
