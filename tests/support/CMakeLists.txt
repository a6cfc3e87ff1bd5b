# Shared test support: Catch2's main, the finite-difference helper, temp folders.
add_library(colearn_test_support STATIC catch_main.cpp)
target_include_directories(colearn_test_support PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(colearn_test_support PUBLIC Catch2::Catch2 colearn_host)
target_compile_definitions(colearn_test_support PUBLIC
  COLEARN_TEST_BUILD_DIR="${PROJECT_BINARY_DIR}"
  COLEARN_TEST_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# colearn_add_test(<name> SOURCES <files...> [LIBRARIES <targets...>])
# One Catch2 executable registered with CTest, test case by test case.
function(colearn_add_test name)
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBRARIES" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE colearn_test_support ${ARG_LIBRARIES})
  set_target_properties(${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/tests)
  # Catch2 exits 0 when a filter matches no test case: make that a failure, so a test case
  # whose name CMake's list splitting mangles (a ';' or an unbalanced '[') cannot pass unseen.
  catch_discover_tests(${name} TEST_PREFIX "${name}: " PROPERTIES TIMEOUT 600 FAIL_REGULAR_EXPRESSION "No tests ran")
endfunction()
