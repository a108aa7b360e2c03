// Fuzz target, built once per learner kind (RMX_FUZZ_KIND): a peer's model of that kind whose envelope
// is well-formed (checksum recomputed), so every input reaches the kind's payload decoder the way the
// daemon's intake does (core::Open, then Registry::Validate -> Learner::Restore).
// Input: schema u32, meta (bytes), then the payload (the rest).
#include <cstddef>
#include <cstdint>

#include "core/model.h"
#include "fuzz/fuzz_input.h"
#include "learn/registry.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static const rmx::learn::Registry* registry = [] {
    auto* r = new rmx::learn::Registry;
    rmx::learn::RegisterBuiltinKinds(*r);
    return r;
  }();
  rmx::fuzz::Reader in(data, size);
  rmx::core::WireModel w;
  w.owner = "peer";
  w.learner = "fuzzed";
  w.kind = RMX_FUZZ_KIND;
  w.version = 1;
  w.schema = in.U32();
  w.meta = in.Bytes();
  w.payload = in.Rest();
  w.checksum = rmx::core::ComputeChecksum(w);
  auto model = rmx::core::Open(w);
  if (!model.ok()) return 0;
  (void)registry->Validate(*model);
  return 0;
}
