colearn_add_plugin(colearn_activation_sigmoid KIND activation SOURCES sigmoid.cpp)
# GCC 12 with -march=native reports false 'may be used uninitialized' warnings inside its
# own AVX-512 intrinsics (the _mm512_undefined_* placeholders) when it inlines Eigen's
# vectorised exp, tanh, min/max; the code is fine.
target_compile_options(colearn_activation_sigmoid PRIVATE $<$<CXX_COMPILER_ID:GNU>:-Wno-maybe-uninitialized>)

if(COLEARN_BUILD_TESTS)
  colearn_add_test(test_activation_sigmoid SOURCES test_sigmoid.cpp)
  target_compile_options(test_activation_sigmoid PRIVATE $<$<CXX_COMPILER_ID:GNU>:-Wno-maybe-uninitialized>)
  add_dependencies(test_activation_sigmoid colearn_activation_sigmoid)
endif()
