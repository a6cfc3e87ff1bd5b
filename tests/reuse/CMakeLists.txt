# Reusing a model (issue 9 item 4): a finished run's model.ckpt, `init_from:` and
# `colearn eval`, through the real CLI on real MNIST ($COLEARN_DATA_DIR/mnist; a synthetic
# MNIST-format set when it is not there), and the control task's init_from on the UR5e.
colearn_add_test(test_reuse SOURCES test_reuse.cpp)
add_dependencies(test_reuse colearn colearn_dataset_idx colearn_learner_sgd colearn_learner_collaborative
                 colearn_activation_sigmoid colearn_activation_identity colearn_plant_ur5e colearn_dataset_robot_log
                 colearn_controller_resolved_rate colearn_trajectory_circle)
