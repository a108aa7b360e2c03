// Labelled CSV files for `rmxctl ingest` and `rmxctl eval`: a header with the learner's input
// dimensions by name, then `label` (and optionally `context_id`); one instance per row. Malformed
// rows are reported by line number and skipped; good rows are kept. An empty cell or "nan" is missing.
#pragma once

#include <cstdint>
#include <istream>
#include <string>
#include <vector>

#include "core/dataset.h"

namespace rmx::core {

struct CsvRowError {
  long line = 0;  // 1-based line number in the file
  std::string reason;
};

struct CsvDataset {
  Dataset data;
  std::vector<CsvRowError> errors;
};

// Bounds on what one line makes the reader hold (the config's limits.csv_line_bytes and csv_field_bytes,
// whose defaults these are): a longer line is skipped without being read into memory; a longer cell
// skips its row. Line bytes count without the line end.
struct CsvLimits {
  uint64_t line_bytes = uint64_t(1) << 20;
  uint64_t field_bytes = uint64_t(64) << 10;
};

// kInvalidArgument when the header is missing, longer than a limit, has no `label` column or repeats a
// name; row problems go to `errors`, not the Status. Reads `in` one bounded line at a time.
Result<CsvDataset> ParseCsvDataset(std::istream& in, const CsvLimits& limits = {});
Result<CsvDataset> ParseCsvDataset(const std::string& text, const CsvLimits& limits = {});
// kIo when the file cannot be read.
Result<CsvDataset> ReadCsvDataset(const std::string& path, const CsvLimits& limits = {});

}  // namespace rmx::core
