# Tests of the shared test helpers themselves (tests/support): a checker that cannot fail
# would make every test that uses it worthless.
colearn_add_test(test_support_helpers SOURCES test_finite_difference.cpp test_temp_dir.cpp)
# GCC 12 + -march=native: false 'may be used uninitialized' inside its AVX-512 intrinsics
# when inlining Eigen's vectorised exp/sin and reductions.
target_compile_options(test_support_helpers PRIVATE $<$<CXX_COMPILER_ID:GNU>:-Wno-maybe-uninitialized>)
