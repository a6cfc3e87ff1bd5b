// Where the host looks for things: its own plugins, the data cache.
#pragma once

#include <string>

namespace colearn::host {

/// Folder of the running executable (from /proc/self/exe).
std::string executable_dir();

/// The data cache: $COLEARN_DATA_DIR if set, else <source tree>/data (where
/// scripts/fetch-data.sh puts MNIST).
std::string default_data_dir();

}  // namespace colearn::host
