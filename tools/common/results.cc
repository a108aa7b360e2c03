#include "common/results.h"

#include <algorithm>
#include <cstdio>
#include <fstream>
#include <limits>

namespace rmx::tools {
namespace {

using Json = nlohmann::json;

// Continued fraction of the incomplete beta function (modified Lentz), Numerical Recipes §6.4.
double BetaFraction(double a, double b, double x) {
  constexpr int kMaxIterations = 300;
  constexpr double kEps = 1e-15, kTiny = 1e-300;
  const double qab = a + b, qap = a + 1, qam = a - 1;
  double c = 1, d = 1 - qab * x / qap;
  if (std::fabs(d) < kTiny) d = kTiny;
  d = 1 / d;
  double h = d;
  for (int m = 1; m <= kMaxIterations; m++) {
    const int m2 = 2 * m;
    double aa = m * (b - m) * x / ((qam + m2) * (a + m2));
    d = 1 + aa * d;
    d = std::fabs(d) < kTiny ? kTiny : d;
    c = 1 + aa / c;
    c = std::fabs(c) < kTiny ? kTiny : c;
    d = 1 / d;
    h *= d * c;
    aa = -(a + m) * (qab + m) * x / ((a + m2) * (qap + m2));
    d = 1 + aa * d;
    d = std::fabs(d) < kTiny ? kTiny : d;
    c = 1 + aa / c;
    c = std::fabs(c) < kTiny ? kTiny : c;
    d = 1 / d;
    const double del = d * c;
    h *= del;
    if (std::fabs(del - 1) < kEps) break;
  }
  return h;
}

// I_x(a, b), the regularised incomplete beta function.
double RegularisedBeta(double a, double b, double x) {
  if (x <= 0) return 0;
  if (x >= 1) return 1;
  const double front = std::exp(std::lgamma(a + b) - std::lgamma(a) - std::lgamma(b) + a * std::log(x) + b * std::log1p(-x));
  if (x < (a + 1) / (a + b + 2)) return front * BetaFraction(a, b, x) / a;
  return 1 - front * BetaFraction(b, a, 1 - x) / b;
}

}  // namespace

SeedSummary Summarise(const std::vector<double>& values) {
  SeedSummary s;
  std::vector<double> v;
  for (double x : values)
    if (std::isfinite(x)) v.push_back(x);
  s.n = int(v.size());
  if (v.empty()) return s;
  double sum = 0;
  for (double x : v) sum += x;
  s.mean = sum / double(v.size());
  double ss = 0;
  for (double x : v) ss += (x - s.mean) * (x - s.mean);
  s.sd = v.size() > 1 ? std::sqrt(ss / double(v.size() - 1)) : 0.0;
  return s;
}

std::string Fixed(double v, int digits) {
  if (std::isnan(v)) return "—";
  char b[64];
  std::snprintf(b, sizeof b, "%.*f", digits, v);
  return b;
}

double PairedT(const std::vector<double>& a, const std::vector<double>& b) {
  std::vector<double> d;
  for (size_t i = 0; i < std::min(a.size(), b.size()); i++)
    if (std::isfinite(a[i]) && std::isfinite(b[i])) d.push_back(a[i] - b[i]);
  if (d.size() < 2) return NAN;
  const SeedSummary s = Summarise(d);
  if (s.sd == 0) return s.mean == 0 ? NAN : std::copysign(std::numeric_limits<double>::infinity(), s.mean);
  return s.mean / (s.sd / std::sqrt(double(d.size())));
}

std::pair<double, double> WelchT(const std::vector<double>& a, const std::vector<double>& b) {
  const SeedSummary x = Summarise(a), y = Summarise(b);
  if (x.n < 2 || y.n < 2) return {NAN, NAN};
  const double va = x.sd * x.sd / x.n, vb = y.sd * y.sd / y.n;
  if (va + vb == 0) return {NAN, NAN};
  const double t = (x.mean - y.mean) / std::sqrt(va + vb);
  const double df = (va + vb) * (va + vb) / (va * va / (x.n - 1) + vb * vb / (y.n - 1));
  return {t, df};
}

double TwoSidedP(double t, double df) {
  if (std::isnan(t) || !(df > 0)) return NAN;
  if (std::isinf(t)) return 0;
  return RegularisedBeta(df / 2, 0.5, df / (df + t * t));
}

double CriticalT(double alpha, double df) {
  double lo = 0, hi = 1;
  while (TwoSidedP(hi, df) > alpha && hi < 1e12) hi *= 2;
  for (int i = 0; i < 200; i++) {
    const double mid = 0.5 * (lo + hi);
    (TwoSidedP(mid, df) > alpha ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

void ResultsJson::Add(const std::string& table, const std::string& condition, const std::vector<double>& values,
                      double paper, const Json& extra) {
  const SeedSummary s = Summarise(values);
  auto number = [](double v) { return std::isfinite(v) ? Json(v) : Json(nullptr); };
  Json values_json = Json::array();
  for (double v : values) values_json.push_back(number(v));
  Json f = {{"table", table}, {"condition", condition}, {"seeds", s.n},       {"mean", number(s.mean)},
            {"sd", number(s.sd)}, {"paper", number(paper)}, {"values", values_json}};
  for (const auto& [k, v] : extra.items()) f[k] = v;
  figures_.push_back(std::move(f));
}

Json ResultsJson::ToJson() const {
  Json j = facts_;
  j["name"] = name_;
  j["figures"] = figures_;
  return j;
}

Status ResultsJson::Write(const std::string& path) const {
  std::ofstream out(path);
  out << ToJson().dump(1) << "\n";
  if (!out) return Status::Io("cannot write " + path);
  return Status::Ok();
}

}  // namespace rmx::tools
