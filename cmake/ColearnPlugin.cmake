# colearn_add_plugin(<target> KIND <activation|dataset|learner|plant> SOURCES <files...>
#                    [LIBRARIES <targets...>])
#
# Builds one plugin as a MODULE library with hidden visibility (only the handshake entry
# point is exported), linked against the colearn SDK. Used in-tree and by out-of-tree
# plugin projects after find_package(colearn) (see docs/plugins.md).
function(colearn_add_plugin target)
  cmake_parse_arguments(ARG "" "KIND" "SOURCES;LIBRARIES" ${ARGN})
  if(NOT ARG_KIND MATCHES "^(activation|dataset|learner|plant)$")
    message(FATAL_ERROR "colearn_add_plugin(${target}): KIND must be activation, dataset, learner or plant, got '${ARG_KIND}'")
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
