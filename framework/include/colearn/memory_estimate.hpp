// colearn SDK: an optional interface for learners whose memory grows with their
// parameters. A learner that also derives from MemoryEstimate states what setup() would
// allocate, without allocating, and the host refuses a configuration that cannot fit in
// memory before building it (`colearn validate`, and a run before setup(); docs/limits.md).
// Optional (the host asks for it with dynamic_cast): a learner without it is not checked.
//
//     class MyLearner final : public colearn::Learner, public colearn::MemoryEstimate { ... };
#pragma once

#include <string>
#include <vector>

#include "colearn/export.hpp"
#include "colearn/learner.hpp"

namespace colearn {

/// Memory setup() would allocate, by the parameter that decides it.
struct MemoryNeed {
  std::string param;  // "hidden": the key in the learner's params that sets this size
  double bytes = 0;   // a double: a configuration's need may not fit 64 bits
  std::string what;   // "weights and buffers of 2 layers", for the message
};

class COLEARN_EXPORT MemoryEstimate {
 public:
  virtual ~MemoryEstimate();  // defined in libcolearn_sdk: one type_info for every plugin
  /// What setup(shape) would allocate; the large terms suffice (weight matrices,
  /// per-unit buffers).
  virtual std::vector<MemoryNeed> memory_needs(const ProblemShape& shape) const = 0;
};

}  // namespace colearn
