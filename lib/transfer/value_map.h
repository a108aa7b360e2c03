// How the values of two robots' paired properties correspond (rmx's extension of Kira 2010 §3.2,
// after Kira & Long 2007, "Modeling robot differences by leveraging a physically shared context").
// The property mapping says which of the peer's properties is which of ours; on robots with other
// cameras or colour spaces the same object still has other memberships on each (an HSV robot's
// "orange" is not an RGB robot's "orange", value for value). Both robots observed the same
// instances, so a linear map from the peer's paired memberships to ours can be fitted to them:
//
//   u_own ≈ W · [u_peer; 1],   u = s^(1/T)  (the object classifier's membership transform, T = 8)
//
// by ridge regression over the shared instances where every paired value is present, one row of W
// per own property of the pairs. A transferred support vector is then carried into the own space
// through W rather than copied value for value. Measured in docs/results/kira.md (ablation).
#pragma once

#include <map>
#include <string>

#include "core/mapping.h"
#include "core/status.h"
#include "transfer/confusion_mapping.h"

namespace rmx::transfer {

struct ValueMapOptions {
  double temperature = 8;  // u = s^(1/T)
  double ridge = 1e-2;     // λ, relative to the mean diagonal of the inputs' Gram matrix
  int min_instances = 0;   // fewer complete shared instances: no value map; 0 = 2 × (pairs + 1)
};

// The value map for `pairs` (peer name -> own name) from paired memberships. kFailedPrecondition
// when too few shared instances have every paired value present ("value map: 12 complete shared
// instances, 22 needed"); kInvalidArgument when a pair names a column that is not in the evidence.
Result<core::ValueMap> FitValueMap(const PairedMemberships& evidence, const std::map<std::string, std::string>& pairs,
                                   const ValueMapOptions& options = {});
// (Applying one is core::ValueMap::Apply: the learners that consume mappings do not depend on
// lib/transfer.)

}  // namespace rmx::transfer
