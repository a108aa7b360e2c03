// The table of learner kinds this build knows. Kinds are registered explicitly, from one place
// (RegisterBuiltinKinds), not by static initialisers. Thread-safe for reading once built.
#pragma once

#include <functional>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "core/options.h"
#include "learn/learner.h"

namespace rmx::learn {

// What a kind's Predict answers: a class (Evaluate reports accuracy, precision, recall), a value
// whose label is a decimal number (Evaluate reports MSE), or nothing to evaluate on rows (a policy
// learning by acting).
enum class Task { kClassification, kRegression, kControl };

// How two robots agree the core::Mapping a kind's Merge consumes (daemon/negotiator.cc):
//   kNone        merges under the identity (or by_name) mapping only
//   kProperties  paired property memberships of shared observations (Kira 2010, eq. 2) -> pairs
//   kKappa       paired certainty scores of shared observations (traversability, eq. 1-2) -> scalars
//                kappa, theta; Predict must then report scores "own_cost" and "own_a" (a: lower is
//                more certain), which the daemon publishes as rmx/Certainty (certainty u = -a), and the
//                learner's options must include "theta"
//   kNames       the variables and actions both robots declare (their feature spaces), equal names
//                corresponding unless the learner's config says otherwise (Q-value reuse's chi) -> pairs
enum class MappingMethod { kNone, kProperties, kKappa, kNames };

struct KindInfo {
  std::string kind;
  std::string description;
  uint32_t schema = 1;                        // newest payload schema this build writes and reads
  Task task = Task::kClassification;
  MappingMethod mapping = MappingMethod::kNone;
  std::vector<core::OptionSpec> options;
  std::function<std::unique_ptr<Learner>(const LearnerContext&, const core::Options&)> create;
  // Optional: the checks a scratch learner's Restore makes, without building the learner (less
  // memory for a large model). Registry::Validate uses it when set, Restore otherwise.
  std::function<Status(const core::Model&)> validate;
};

class Registry {
 public:
  // kAlreadyExists for a kind registered twice.
  Status Add(KindInfo info);
  // nullptr for an unknown kind.
  const KindInfo* Find(const std::string& kind) const;
  std::vector<std::string> Kinds() const;

  // Creates a learner after checking its options; kNotFound for an unknown kind, kInvalidArgument
  // for bad options (the message names the option).
  Result<std::unique_ptr<Learner>> Create(const std::string& kind, const LearnerContext& ctx,
                                          const std::map<std::string, core::OptionValue>& options) const;

  // Decodes a peer's model with a scratch learner of its kind, without touching any hosted learner.
  // kUnsupported for an unknown kind or a newer schema; kCorrupt when it does not decode.
  Status Validate(const core::Model& model) const;

 private:
  std::map<std::string, KindInfo> kinds_;
};

// Registers every kind this build ships.
void RegisterBuiltinKinds(Registry& registry);

}  // namespace rmx::learn
