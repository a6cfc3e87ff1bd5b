# Host-level tests, one folder per area. Plugin tests live beside each plugin.
file(GLOB COLEARN_TEST_DIRS LIST_DIRECTORIES true ${CMAKE_CURRENT_SOURCE_DIR}/*)
list(SORT COLEARN_TEST_DIRS)
foreach(dir ${COLEARN_TEST_DIRS})
  get_filename_component(leaf ${dir} NAME)
  if(NOT leaf STREQUAL "support" AND EXISTS ${dir}/CMakeLists.txt)
    add_subdirectory(${dir})
  endif()
endforeach()
