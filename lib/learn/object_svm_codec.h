// The payload of an object-svm model (CBOR; numeric arrays as binary little-endian doubles,
// core/cbor.h). Schema 2:
//   {"inputs": [feature names],
//    "classes": [object class names],
//    "support_vectors": d×n matrix, one distinct support vector per column (input space, NaN = missing),
//    "imputed", "imputed_var": d×n matrices: the kernel-space mean and variance each missing value
//                   was trained with (NaN / 0 where the value is present or was left out),
//    "sv_labels": [n indices into classes: the class each support vector is an instance of],
//    "classifiers": [one per class: {"kernel": "rbf"|"linear", "gamma", "temperature", "rho",
//                    "sv": [k distinct indices into support_vectors], "alpha": k doubles,
//                    "fill_mean", "fill_var": d doubles (NaN mean = absent),
//                    optional "source": {"owner","learner","version","mapping"} = received, used as is}],
//    "transferred": [{"source": {...}, "x": d×m matrix, one instance per column, "labels": [m names]}],
//    "trained_instances": int, "basis": string}
// Schema 1 (rmx before 0.2) has no imputed*, temperature, fill* or basis: it decodes as a model whose
// missing values are left out of the kernel, which is what it meant.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "core/model.h"
#include "core/status.h"
#include "learn/object_svm_state.h"

namespace rmx::learn {

inline constexpr uint32_t kObjectSvmSchema = 2;

// Each classifier's support vectors are written once per distinct (values, imputation, label); two
// columns of one classifier that are the same (translation can make them so) are written once with
// their alphas summed, which leaves f unchanged.
core::Bytes EncodeObjectSvm(const ObjectSvmState& s, const std::vector<std::string>& inputs);

struct DecodedObjectSvm {
  std::vector<std::string> inputs;
  ObjectSvmState state;
};

// kCorrupt for anything that does not decode or is inconsistent (sizes, indices, non-finite α/ρ/γ,
// infinite values, an unknown kernel, an index repeated within a classifier, an imputation where a
// value is present, memberships outside [0, 1] under a temperature).
Result<DecodedObjectSvm> DecodeObjectSvm(const core::Bytes& payload, uint32_t schema);

}  // namespace rmx::learn
