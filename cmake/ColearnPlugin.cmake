# colearn_add_plugin(<target> KIND <activation|dataset|learner|plant|controller|trajectory> SOURCES <files...>
#                    [LIBRARIES <targets...>])
#
# Builds one plugin as a MODULE library with hidden visibility (only the handshake entry
# point is exported), linked against the colearn SDK. Used in-tree and by out-of-tree
# plugin projects after find_package(colearn) (see docs/plugins.md).
function(colearn_add_plugin target)
  cmake_parse_arguments(ARG "" "KIND" "SOURCES;LIBRARIES" ${ARGN})
  if(NOT ARG_KIND MATCHES "^(activation|dataset|learner|plant|controller|trajectory)$")
    message(FATAL_ERROR "colearn_add_plugin(${target}): KIND must be activation, dataset, learner, plant, controller or trajectory, got '${ARG_KIND}'")
  endif()
  # Out of tree: a different compiler family or major version gives a different ABI tag,
  # and colearn would refuse the library at load time. Say so now instead.
  if(DEFINED colearn_CXX_COMPILER_ID AND CMAKE_CXX_COMPILER_ID)
    string(REGEX MATCH "^[0-9]+" colearn_major "${colearn_CXX_COMPILER_VERSION}")
    string(REGEX MATCH "^[0-9]+" this_major "${CMAKE_CXX_COMPILER_VERSION}")
    if(NOT CMAKE_CXX_COMPILER_ID STREQUAL colearn_CXX_COMPILER_ID OR NOT this_major STREQUAL colearn_major)
      message(WARNING "colearn_add_plugin(${target}): colearn was built with ${colearn_CXX_COMPILER_ID} "
                      "${colearn_CXX_COMPILER_VERSION}, this project uses ${CMAKE_CXX_COMPILER_ID} "
                      "${CMAKE_CXX_COMPILER_VERSION}; colearn will refuse the plugin (ABI tag mismatch). "
                      "Configure with -DCMAKE_CXX_COMPILER=<the compiler colearn used>.")
    endif()
  endif()
  add_library(${target} MODULE ${ARG_SOURCES})
  if(TARGET colearn::sdk)
    target_link_libraries(${target} PRIVATE colearn::sdk)
  else()
    target_link_libraries(${target} PRIVATE colearn_sdk)
  endif()
  if(ARG_LIBRARIES)
    target_link_libraries(${target} PRIVATE ${ARG_LIBRARIES})
  endif()
  set_target_properties(${target} PROPERTIES
    PREFIX "lib"
    CXX_VISIBILITY_PRESET hidden
    VISIBILITY_INLINES_HIDDEN ON
    CXX_STANDARD 17
    CXX_STANDARD_REQUIRED ON)
  if(DEFINED COLEARN_PLUGIN_OUTPUT_DIR)
    set_target_properties(${target} PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${COLEARN_PLUGIN_OUTPUT_DIR})
  endif()
  if(DEFINED COLEARN_PLUGIN_INSTALL_DIR)
    install(TARGETS ${target} LIBRARY DESTINATION ${COLEARN_PLUGIN_INSTALL_DIR})
    # Installed plugins find the installed libcolearn_sdk beside lib/colearn/plugins.
    set_target_properties(${target} PROPERTIES INSTALL_RPATH "$ORIGIN/../..")
  endif()
endfunction()
