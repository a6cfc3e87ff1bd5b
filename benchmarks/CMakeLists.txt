# Benchmark programs (not tests): build/bin/collab_bench measures the collaborative
# learner's samples/s on MNIST and the memory-traffic bound of this machine (docs/PERFORMANCE.md).
if(TARGET colearn_learner_collaborative)
  add_executable(collab_bench collab_bench.cpp)
  target_link_libraries(collab_bench PRIVATE colearn_host colearn_learner_collaborative_core)
  add_dependencies(collab_bench colearn_learner_collaborative colearn_activation_sigmoid)
endif()
