colearn_add_plugin(colearn_learner_sgd KIND learner
  SOURCES sgd_learner.cpp sgd_network.cpp sgd_spec.cpp
  LIBRARIES fmt::fmt)

if(COLEARN_BUILD_TESTS)
  colearn_add_test(test_learner_sgd SOURCES test_sgd.cpp)
  add_dependencies(test_learner_sgd colearn_learner_sgd colearn_activation_sigmoid colearn_activation_tanh
                   colearn_activation_identity)
endif()
