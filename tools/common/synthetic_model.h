// Property models of a chosen size for benchmarks and transfer tests: valid envelopes of kind
// "property" (they pass a daemon's verification and validation) whose payload grows with the number
// of properties. Contents are pseudo-random, so no two properties (and no two chunks) are alike.
#pragma once

#include <cstdint>
#include <string>

#include "core/model.h"
#include "core/status.h"

namespace rmx::tools {

struct SyntheticModelSpec {
  std::string owner = "bench-a";
  std::string learner = "big";
  uint64_t version = 1;
  size_t target_bytes = 65536;  // payload size aimed at; the result is within one property (~66 KB) of it
  uint64_t seed = 1;
  // Perturbs the mean of this many properties (same byte length): "a small change to a large model".
  int changed_properties = 0;
};

// Never fails for sizes up to a few GB; kInvalidArgument for target_bytes 0.
Result<core::Model> SyntheticPropertyModel(const SyntheticModelSpec& spec);

}  // namespace rmx::tools
