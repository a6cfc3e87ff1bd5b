# libFuzzer targets (docs/fuzzing.md), built only with -DCOLEARN_FUZZ=ON and clang; the
# whole tree is then compiled with coverage instrumentation (top-level CMakeLists.txt).
# tests/fuzz/run_fuzzers.sh runs each one; scripts/sanitize.sh does so in CI.
if(NOT COLEARN_FUZZ)
  return()
endif()

function(colearn_add_fuzzer name)
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBRARIES;PLUGINS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_options(${name} PRIVATE -fsanitize=fuzzer)
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR} ${PROJECT_SOURCE_DIR}/tests/support)
  target_link_libraries(${name} PRIVATE colearn_host ${ARG_LIBRARIES})
  set_target_properties(${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/tests/fuzz)
  if(ARG_PLUGINS)
    add_dependencies(${name} ${ARG_PLUGINS})
  endif()
endfunction()

set(COLEARN_IDX_DIR ${PROJECT_SOURCE_DIR}/plugins/dataset/idx)
colearn_add_fuzzer(fuzz_idx SOURCES fuzz_idx.cpp ${COLEARN_IDX_DIR}/idx_file.cpp LIBRARIES ZLIB::ZLIB)
target_include_directories(fuzz_idx PRIVATE ${COLEARN_IDX_DIR})
colearn_add_fuzzer(fuzz_robot_log SOURCES fuzz_robot_log.cpp PLUGINS colearn_dataset_robot_log)
colearn_add_fuzzer(fuzz_overrides SOURCES fuzz_overrides.cpp)
colearn_add_fuzzer(fuzz_experiment SOURCES fuzz_experiment.cpp
                   PLUGINS colearn_dataset_idx colearn_dataset_robot_log colearn_learner_sgd
                           colearn_learner_collaborative colearn_plant_ur5e colearn_activation_sigmoid
                           colearn_activation_tanh colearn_activation_leaky_relu colearn_activation_identity)
colearn_add_fuzzer(fuzz_plugin_loader SOURCES fuzz_plugin_loader.cpp
                   PLUGINS colearn_activation_identity colearn_activation_sigmoid)

colearn_add_fuzzer(fuzz_checkpoint SOURCES fuzz_checkpoint.cpp LIBRARIES ZLIB::ZLIB
                   PLUGINS colearn_learner_sgd colearn_learner_collaborative colearn_activation_sigmoid
                           colearn_activation_tanh colearn_activation_identity)

add_executable(fuzz_seeds fuzz_seeds.cpp)
target_include_directories(fuzz_seeds PRIVATE ${PROJECT_SOURCE_DIR}/tests/support)
target_link_libraries(fuzz_seeds PRIVATE colearn_host fmt::fmt ZLIB::ZLIB)
add_dependencies(fuzz_seeds colearn_learner_sgd colearn_learner_collaborative colearn_activation_sigmoid
                 colearn_activation_tanh colearn_activation_identity)
set_target_properties(fuzz_seeds PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/tests/fuzz)
