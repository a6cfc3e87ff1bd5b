# The SDK runtime (what plugins link) and the host (loader, config, runs, CLI).

add_library(colearn_sdk SHARED src/sdk/params.cpp)
add_library(colearn::sdk ALIAS colearn_sdk)
target_include_directories(colearn_sdk PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(colearn_sdk PUBLIC Eigen3::Eigen PRIVATE fmt::fmt)
# The SDK headers use C++17 (std::variant, inline variables): every user of the target,
# in tree or out of tree through find_package(colearn), compiles as C++17 at least.
target_compile_features(colearn_sdk PUBLIC cxx_std_17)
set_target_properties(colearn_sdk PROPERTIES EXPORT_NAME sdk VERSION ${PROJECT_VERSION} SOVERSION 0)
install(TARGETS colearn_sdk EXPORT colearnTargets LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(DIRECTORY include/colearn DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})

# The host: everything the CLI does, as a library the tests link too.
file(GLOB_RECURSE COLEARN_HOST_SOURCES CONFIGURE_DEPENDS src/host/*.cpp)
add_library(colearn_host STATIC ${COLEARN_HOST_SOURCES})
target_include_directories(colearn_host PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(colearn_host PUBLIC colearn_sdk yaml-cpp fmt::fmt nlohmann_json::nlohmann_json
                                          Boost::filesystem Threads::Threads ${CMAKE_DL_LIBS})
target_compile_definitions(colearn_host PUBLIC
  COLEARN_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  COLEARN_BUILD_PLUGIN_DIR="${COLEARN_PLUGIN_OUTPUT_DIR}")

add_executable(colearn src/cli/main.cpp)
target_link_libraries(colearn PRIVATE colearn_host)
set_target_properties(colearn PROPERTIES INSTALL_RPATH "$ORIGIN/../${CMAKE_INSTALL_LIBDIR}")
install(TARGETS colearn RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
