// Fuzz target: a labelled CSV file as `rmxctl ingest` and `rmxctl eval` read it. A dataset that
// parses must also be consistent (rows, labels and features agree), or the target aborts.
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string>

#include "core/csv_dataset.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  auto parsed = rmx::core::ParseCsvDataset(std::string(reinterpret_cast<const char*>(data), size));
  if (parsed.ok() && !parsed->data.Validate().ok()) std::abort();
  return 0;
}
