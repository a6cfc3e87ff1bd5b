# The collaborative end-to-end learner (SPEC.md sections 1-3, 6). The learner's code is a
# static library so that the plugin, its tests and benchmarks/collab_bench share one build.
add_library(colearn_learner_collaborative_core STATIC collaborative_learner.cpp collaborative_spec.cpp
            engine_setup.cpp engine_step.cpp engine_gains.cpp engine_deferred.cpp gain_rule.cpp)
target_include_directories(colearn_learner_collaborative_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(colearn_learner_collaborative_core PUBLIC colearn_sdk)
set_target_properties(colearn_learner_collaborative_core PROPERTIES
  POSITION_INDEPENDENT_CODE ON
  CXX_VISIBILITY_PRESET hidden
  VISIBILITY_INLINES_HIDDEN ON)
# Contraction to FMA is part of the kernels' numbers: both update orders use the same
# expressions, so fused and straightforward runs still agree bit for bit (tested).
target_compile_options(colearn_learner_collaborative_core PRIVATE -ffp-contract=fast
  $<$<CXX_COMPILER_ID:GNU>:-Wno-maybe-uninitialized>)  # GCC 12 false positives inside Eigen's AVX-512 kernels

colearn_add_plugin(colearn_learner_collaborative KIND learner SOURCES plugin.cpp
                   LIBRARIES colearn_learner_collaborative_core)

if(COLEARN_BUILD_TESTS)
  colearn_add_test(test_learner_collaborative SOURCES test_collaborative.cpp test_delay_aware.cpp test_collab_variants.cpp
                   LIBRARIES colearn_learner_collaborative_core)
  add_dependencies(test_learner_collaborative colearn_learner_collaborative colearn_activation_sigmoid
                   colearn_activation_identity)
  # The test's reference implementations of the kernels compare bit for bit: same contraction.
  target_compile_options(test_learner_collaborative PRIVATE -ffp-contract=fast)
endif()
