// Fuzz target: a robot config file (rmxd --config): the JSON parser, the schema check, the
// cross-field checks, and each learner's options checked against its kind, as Daemon::Create does.
#include <cstddef>
#include <cstdint>
#include <string>

#include "core/config.h"
#include "learn/registry.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static const rmx::learn::Registry* registry = [] {
    auto* r = new rmx::learn::Registry;
    rmx::learn::RegisterBuiltinKinds(*r);
    return r;
  }();
  auto config = rmx::core::ParseConfig(std::string(reinterpret_cast<const char*>(data), size));
  if (!config.ok()) return 0;
  for (const auto& l : config->learners)
    if (const auto* info = registry->Find(l.kind)) (void)rmx::core::ResolveOptions(info->options, l.options);
  return 0;
}
