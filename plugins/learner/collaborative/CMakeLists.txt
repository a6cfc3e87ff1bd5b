# The collaborative end-to-end learner (SPEC.md sections 1-3, 6). The learner's code is a
# static library so that the plugin, its tests and benchmarks/collab_bench share one build.
add_library(colearn_learner_collaborative_core STATIC collaborative_learner.cpp collaborative_spec.cpp
            engine_setup.cpp engine_step.cpp engine_gains.cpp engine_deferred.cpp gain_rule.cpp
            column_kernels_build.cpp)
# The W_j passes once more for AVX-512, taken at run time where the CPU has it (simd: auto;
# column_kernel_table.hpp): same numbers bit for bit, twice the FMA width. Only where the
# build's own target lacks it: x86-64 with COLEARN_ARCH portable or none.
include(CheckCXXCompilerFlag)
check_cxx_compiler_flag(-march=x86-64-v4 COLEARN_COMPILER_HAS_X86_64_V4)
if(CMAKE_SYSTEM_PROCESSOR MATCHES "^(x86_64|AMD64|amd64)$" AND NOT COLEARN_ARCH STREQUAL "native"
   AND COLEARN_COMPILER_HAS_X86_64_V4)
  target_sources(colearn_learner_collaborative_core PRIVATE column_kernels_avx512.cpp)
  # The file's own -march comes last, so it wins over the project's.
  set_source_files_properties(column_kernels_avx512.cpp PROPERTIES COMPILE_OPTIONS "-march=x86-64-v4;-mtune=generic")
  target_compile_definitions(colearn_learner_collaborative_core PRIVATE COLEARN_AVX512_KERNELS)
  set(COLEARN_AVX512_KERNELS_BUILT ON CACHE INTERNAL "the collaborative learner carries AVX-512 passes")
else()
  set(COLEARN_AVX512_KERNELS_BUILT OFF CACHE INTERNAL "the collaborative learner carries AVX-512 passes")
endif()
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
                   test_simd_and_screening.cpp
                   LIBRARIES colearn_learner_collaborative_core)
  add_dependencies(test_learner_collaborative colearn_learner_collaborative colearn_activation_sigmoid
                   colearn_activation_identity)
  if(COLEARN_AVX512_KERNELS_BUILT)
    find_program(COLEARN_OBJDUMP objdump REQUIRED)
    add_test(NAME collaborative_avx512_confined
             COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/check_avx512_confined.sh ${COLEARN_OBJDUMP}
                     $<TARGET_FILE:colearn_learner_collaborative>)
  endif()
  # The test's reference implementations of the kernels compare bit for bit: same contraction.
  target_compile_options(test_learner_collaborative PRIVATE -ffp-contract=fast)
endif()
