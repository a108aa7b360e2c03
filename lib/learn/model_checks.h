// Checks and messages every learner kind shares when it restores or merges a model.
#pragma once

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "core/model.h"
#include "core/status.h"

namespace rmx::learn {

// The preamble of every kind's Restore / Merge: kUnsupported for a model of another kind ("a 'x'
// model cannot be restored into a <kind> learner") or a schema newer than `newest` ("<kind> schema
// N is newer than this build's M"); kCorrupt for schema 0.
Status CheckKindAndSchema(const core::Model& model, std::string_view kind, uint32_t newest);

// "{a,b,c}": names as they appear in error messages.
std::string JoinNames(const std::vector<std::string>& names);

}  // namespace rmx::learn
