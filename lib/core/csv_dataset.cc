#include "core/csv_dataset.h"

#include "core/utf8.h"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <set>
#include <sstream>

namespace rmx::core {
namespace {

std::string Trim(std::string s) {
  auto not_space = [](unsigned char c) { return !std::isspace(c); };
  s.erase(s.begin(), std::find_if(s.begin(), s.end(), not_space));
  s.erase(std::find_if(s.rbegin(), s.rend(), not_space).base(), s.end());
  return s;
}

std::vector<std::string> SplitCsvLine(const std::string& line) {
  std::vector<std::string> cells;
  std::string cur;
  bool quoted = false;
  for (size_t i = 0; i < line.size(); i++) {
    char ch = line[i];
    if (quoted) {
      if (ch == '"' && i + 1 < line.size() && line[i + 1] == '"') cur += '"', i++;
      else if (ch == '"') quoted = false;
      else cur += ch;
    } else if (ch == '"') {
      quoted = true;
    } else if (ch == ',') {
      cells.push_back(Trim(cur));
      cur.clear();
    } else {
      cur += ch;
    }
  }
  cells.push_back(Trim(cur));
  return cells;
}

}  // namespace

Result<CsvDataset> ParseCsvDataset(const std::string& text) {
  std::istringstream in(text);
  std::string line;
  long lineno = 0;
  std::vector<std::string> header;
  while (std::getline(in, line)) {
    lineno++;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (!Trim(line).empty()) {
      header = SplitCsvLine(line);
      break;
    }
  }
  if (header.empty()) return Status::InvalidArgument("CSV has no header line");
  if (std::set<std::string>(header.begin(), header.end()).size() != header.size())
    return Status::InvalidArgument("CSV header repeats a column name");
  long label_col = -1, ctx_col = -1;
  std::vector<long> feature_cols;
  CsvDataset out;
  for (long i = 0; i < long(header.size()); i++) {
    if (header[i] == "label") label_col = i;
    else if (header[i] == "context_id") ctx_col = i;
    else if (header[i].empty()) return Status::InvalidArgument("CSV header has an empty column name");
    else if (!IsUtf8(header[i]))
      return Status::InvalidArgument("CSV header: column " + std::to_string(i + 1) + "'s name is not valid UTF-8");
    else feature_cols.push_back(i), out.data.features.push_back(header[i]);
  }
  if (label_col < 0) return Status::InvalidArgument("CSV header has no 'label' column");
  if (feature_cols.empty()) return Status::InvalidArgument("CSV header names no input dimension");

  std::vector<double> values;
  while (std::getline(in, line)) {
    lineno++;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (Trim(line).empty()) continue;
    std::vector<std::string> cells = SplitCsvLine(line);
    if (cells.size() != header.size()) {
      out.errors.push_back({lineno, "expected " + std::to_string(header.size()) + " cells, got " +
                                        std::to_string(cells.size())});
      continue;
    }
    if (cells[label_col].empty()) {
      out.errors.push_back({lineno, "empty label"});
      continue;
    }
    if (!IsUtf8(cells[label_col]) || (ctx_col >= 0 && !IsUtf8(cells[ctx_col]))) {
      out.errors.push_back({lineno, std::string(IsUtf8(cells[label_col]) ? "context_id" : "label") +
                                        " is not valid UTF-8"});
      continue;
    }
    std::vector<double> row;
    std::string bad;
    for (long c : feature_cols) {
      const std::string& cell = cells[c];
      if (cell.empty() || cell == "nan" || cell == "NaN" || cell == "NA") {
        row.push_back(std::nan(""));
        continue;
      }
      char* end = nullptr;
      errno = 0;
      double v = std::strtod(cell.c_str(), &end);
      if (end != cell.c_str() + cell.size() || errno == ERANGE || !std::isfinite(v)) {
        bad = "column '" + header[c] + "': '" + cell + "' is not a finite number";
        break;
      }
      row.push_back(v);
    }
    if (!bad.empty()) {
      out.errors.push_back({lineno, bad});
      continue;
    }
    values.insert(values.end(), row.begin(), row.end());
    out.data.labels.push_back(cells[label_col]);
    if (ctx_col >= 0) out.data.context_ids.push_back(cells[ctx_col]);
  }
  const long n = long(out.data.labels.size()), d = long(feature_cols.size());
  out.data.x = Eigen::Map<Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>>(values.data(), n, d);
  return out;
}

Result<CsvDataset> ReadCsvDataset(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return Status::Io("cannot read " + path);
  std::ostringstream os;
  os << in.rdbuf();
  return ParseCsvDataset(os.str());
}

}  // namespace rmx::core
