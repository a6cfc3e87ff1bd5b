# One folder per plugin: plugins/<kind>/<name>/CMakeLists.txt calls colearn_add_plugin().
file(GLOB COLEARN_PLUGIN_DIRS LIST_DIRECTORIES true ${CMAKE_CURRENT_SOURCE_DIR}/*/*)
list(SORT COLEARN_PLUGIN_DIRS)
foreach(dir ${COLEARN_PLUGIN_DIRS})
  if(EXISTS ${dir}/CMakeLists.txt)
    add_subdirectory(${dir})
  endif()
endforeach()
