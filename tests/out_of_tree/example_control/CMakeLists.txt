# An out-of-tree controller and trajectory: what a control researcher's own project needs.
#   cmake -S . -B build -DCMAKE_PREFIX_PATH=<colearn install prefix>
#   cmake --build build
#   cmake --install build --prefix <where your plugins go>
#   COLEARN_PLUGIN_PATH=<where your plugins go>/lib/colearn/plugins colearn plugins
cmake_minimum_required(VERSION 3.18)
project(colearn_control_example LANGUAGES CXX)

# Plugins run inside colearn's per-step loop: build them optimised unless told otherwise.
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

find_package(colearn 0.1 REQUIRED)

colearn_add_plugin(colearn_controller_pi_resolved_rate KIND controller SOURCES pi_resolved_rate.cpp)
colearn_add_plugin(colearn_trajectory_ellipse KIND trajectory SOURCES ellipse.cpp)

include(GNUInstallDirs)
install(TARGETS colearn_controller_pi_resolved_rate colearn_trajectory_ellipse
        LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}/colearn/plugins)
