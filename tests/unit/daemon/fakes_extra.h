// Helpers for the daemon parts' tests beyond fakes.h: rows as a core::Dataset and as the CBOR
// arguments rmxctl sends for them. Header-only.
#pragma once

#include <string>
#include <vector>

#include "core/cbor.h"
#include "core/dataset.h"

namespace rmx::daemon::fake {

inline core::Dataset Rows(const std::vector<std::string>& features, const std::vector<std::vector<double>>& x,
                          const std::vector<std::string>& labels) {
  core::Dataset d;
  d.features = features;
  d.x.resize(long(x.size()), long(features.size()));
  for (size_t i = 0; i < x.size(); i++)
    for (size_t j = 0; j < features.size(); j++) d.x(long(i), long(j)) = x[i][j];
  d.labels = labels;
  return d;
}

// The arguments of a verb that carries rows (DatasetArg's form), plus `extra` fields.
inline core::Json RowsArgs(const core::Dataset& d, core::Json extra = core::Json::object()) {
  extra["features"] = d.features;
  extra["x"] = core::BinaryMatrix(d.x);
  extra["labels"] = d.labels;
  if (!d.context_ids.empty()) extra["context_ids"] = d.context_ids;
  return extra;
}

}  // namespace rmx::daemon::fake
