colearn_add_plugin(colearn_dataset_idx KIND dataset SOURCES idx_dataset.cpp idx_file.cpp
                   LIBRARIES fmt::fmt ZLIB::ZLIB)

if(COLEARN_BUILD_TESTS)
  colearn_add_test(test_dataset_idx SOURCES test_idx.cpp LIBRARIES ZLIB::ZLIB)
  # GCC 12 + -march=native: false 'may be used uninitialized' inside its AVX-512 intrinsics
  # when inlining Eigen's vectorised reductions (minCoeff/maxCoeff).
  target_compile_options(test_dataset_idx PRIVATE $<$<CXX_COMPILER_ID:GNU>:-Wno-maybe-uninitialized>)
  add_dependencies(test_dataset_idx colearn_dataset_idx)
endif()
