// colearn SDK: symbol visibility. Plugins are built with hidden visibility; only the
// handshake entry point and the types whose identity must be shared across libraries
// (exceptions, interfaces with vtables) are exported.
#pragma once

#define COLEARN_EXPORT __attribute__((visibility("default")))
#define COLEARN_C_EXPORT extern "C" __attribute__((visibility("default")))
