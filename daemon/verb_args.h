// Helpers shared by the verb handlers: command arguments (CBOR objects from rmxctl) and the JSON
// forms of stored things in replies.
#pragma once

#include <cstdint>
#include <string>

#include "core/cbor.h"
#include "core/dataset.h"
#include "core/mapping.h"
#include "store/tables.h"

namespace rmx::daemon {

// The arguments as an object ({} for none); kInvalidArgument when they are not a CBOR object.
Result<core::Json> Args(const core::Bytes& body);
// A string argument, "" when absent or not a string.
std::string OptString(const core::Json& args, const char* key);
// Rows of a CSV-derived dataset sent by rmxctl: {"features": [...], "x": matrix, "labels": [...],
// "context_ids"?: [...]}; kInvalidArgument (or the decoder's error) when malformed, or when a feature
// name, label or context id is longer than `field_bytes` (limits.csv_field_bytes), naming it.
Result<core::Dataset> DatasetArg(const core::Json& args, uint64_t field_bytes = UINT64_MAX);

core::Json ModelRow(const store::StoredModel& m);
core::Json MappingJson(const core::Mapping& m);

}  // namespace rmx::daemon
