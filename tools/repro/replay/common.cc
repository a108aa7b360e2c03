// Helpers the tool's files share.
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <ctime>

#include "repro.h"

namespace rmx::repro {

std::string MeanSd(const std::vector<double>& v, int digits) {
  const Summary s = Summarise(v);
  if (s.n == 0 || std::isnan(s.mean)) return "–";
  return Fixed(s.mean, digits) + " ± " + Fixed(s.sd, digits);
}

double Accuracy(const std::vector<std::string>& truth, const std::vector<std::string>& predicted) {
  long right = 0;
  for (size_t i = 0; i < truth.size(); i++) right += i < predicted.size() && truth[i] == predicted[i];
  return truth.empty() ? 0.0 : double(right) / double(truth.size());
}

std::string Fixed(double v, int digits) { return tools::Fixed(v, digits); }

std::string Today() {
  std::time_t t = std::time(nullptr);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%d", std::gmtime(&t));
  return buf;
}

Status Shell(const std::string& command) {
  const int rc = std::system(command.c_str());
  if (rc != 0) return Status::Io("'" + command + "' failed with status " + std::to_string(rc));
  return Status::Ok();
}

}  // namespace rmx::repro
