# An out-of-tree colearn plugin: everything a plugin author's own project needs.
#   cmake -S . -B build -DCMAKE_PREFIX_PATH=<colearn install prefix>
#   cmake --build build
#   COLEARN_PLUGIN_PATH=$PWD/build colearn plugins
cmake_minimum_required(VERSION 3.18)
project(colearn_softsign LANGUAGES CXX)

find_package(colearn 0.1 REQUIRED)

colearn_add_plugin(colearn_activation_softsign KIND activation SOURCES softsign.cpp)

# The plugin's own check, without the host: the class is constructed directly.
add_executable(test_softsign test_softsign.cpp softsign.cpp)
target_link_libraries(test_softsign PRIVATE colearn::sdk)
target_compile_definitions(test_softsign PRIVATE SOFTSIGN_NO_REGISTRATION)
