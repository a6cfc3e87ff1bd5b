// The key function of MemoryEstimate: its vtable and type_info live here, in
// libcolearn_sdk, so that the host's dynamic_cast recognises it in every plugin.
#include "colearn/memory_estimate.hpp"

namespace colearn {
MemoryEstimate::~MemoryEstimate() = default;
}  // namespace colearn
