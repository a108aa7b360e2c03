// What the reproductions report: summaries over seeds, Student's t tests, and the JSON file of every
// figure of their tables (docs/results/<name>.json). Values; not thread-safe to mutate.
#pragma once

#include <cmath>
#include <nlohmann/json.hpp>
#include <string>
#include <utility>
#include <vector>

#include "core/status.h"

namespace rmx::tools {

struct SeedSummary {
  double mean = NAN, sd = NAN;  // sd with the n - 1 denominator (0 for one value)
  int n = 0;                    // finite values summarised (NaNs are left out)
};
SeedSummary Summarise(const std::vector<double>& values);

// Paired t statistic of a - b over the pairs where both are finite: mean(d) / (sd(d) / sqrt(n)).
// NaN when fewer than two pairs; ±infinity when every difference is the same non-zero value.
double PairedT(const std::vector<double>& a, const std::vector<double>& b);
// Welch's t statistic of mean(a) - mean(b) and its degrees of freedom (Welch–Satterthwaite).
std::pair<double, double> WelchT(const std::vector<double>& a, const std::vector<double>& b);

// v with `digits` decimals; "—" for NaN.
std::string Fixed(double v, int digits);

// P(|T| >= |t|) for Student's t with `df` > 0 degrees of freedom, from the regularised incomplete
// beta function I_{df/(df+t²)}(df/2, 1/2) (continued fraction, Numerical Recipes §6.4).
double TwoSidedP(double t, double df);
// The t above which a two-sided test is significant at `alpha` (0 < alpha < 1) with `df` degrees
// of freedom.
double CriticalT(double alpha, double df);

// docs/results/<name>.json: {"name", facts set with Set, "figures": [{"table", "condition",
// "seeds", "mean", "sd", "paper" (null when the paper gives none), "values": per seed, extra...}]}.
class ResultsJson {
 public:
  explicit ResultsJson(std::string name) : name_(std::move(name)) {}
  // A reproduction's file: its name, and the facts "paper", "command" and "seconds".
  ResultsJson(std::string name, const std::string& paper, const std::string& command, double seconds)
      : name_(std::move(name)) {
    Set("paper", paper);
    Set("command", command);
    Set("seconds", seconds);
  }
  void Set(const std::string& key, nlohmann::json value) { facts_[key] = std::move(value); }
  // One figure of table `table`: the per-seed values of `condition` and the paper's value (NaN: none).
  void Add(const std::string& table, const std::string& condition, const std::vector<double>& values,
           double paper = NAN, const nlohmann::json& extra = nlohmann::json::object());
  nlohmann::json ToJson() const;
  // kIo when the file cannot be written.
  Status Write(const std::string& path) const;

 private:
  std::string name_;
  nlohmann::json facts_ = nlohmann::json::object();
  nlohmann::json figures_ = nlohmann::json::array();
};

}  // namespace rmx::tools
