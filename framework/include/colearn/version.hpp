// colearn SDK: version numbers checked by the plugin handshake.
#pragma once

#include <cstddef>  // defines _GLIBCXX_USE_CXX11_ABI used below

/// Bumped whenever an interface, PluginInfo or Params changes incompatibly.
#define COLEARN_API_VERSION 4u

#define COLEARN_STRINGIFY_(x) #x
#define COLEARN_STRINGIFY(x) COLEARN_STRINGIFY_(x)

/// Compiler family, major version and C++ standard library ABI: a plugin built with a
/// different one may not share std::string, std::vector or vtables with the host.
#if defined(__clang__)
#define COLEARN_COMPILER_TAG "clang-" COLEARN_STRINGIFY(__clang_major__)
#elif defined(__GNUC__)
#define COLEARN_COMPILER_TAG "gcc-" COLEARN_STRINGIFY(__GNUC__)
#else
#define COLEARN_COMPILER_TAG "unknown"
#endif

#if defined(_GLIBCXX_USE_CXX11_ABI)
#define COLEARN_ABI_TAG COLEARN_COMPILER_TAG "/libstdc++-cxx11abi" COLEARN_STRINGIFY(_GLIBCXX_USE_CXX11_ABI)
#else
#define COLEARN_ABI_TAG COLEARN_COMPILER_TAG "/other-stdlib"
#endif

namespace colearn {
/// The framework's release, "0.1.0".
const char* framework_version();
}  // namespace colearn
