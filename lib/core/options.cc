#include "core/options.h"

#include <cassert>
#include <cmath>
#include <sstream>

namespace rmx::core {
namespace {

// An integer option's bound for messages; the +-1e300 defaults (beyond int64) mean "unbounded".
std::string IntBound(double b) {
  if (b <= -9.2e18) return "-inf";
  if (b >= 9.2e18) return "inf";
  return std::to_string(int64_t(b));
}

}  // namespace

const char* OptionTypeName(OptionType t) {
  switch (t) {
    case OptionType::kBool: return "boolean";
    case OptionType::kInt: return "integer";
    case OptionType::kNumber: return "number";
    case OptionType::kString: return "string";
  }
  return "?";
}

bool Options::GetBool(const std::string& n) const { return std::get<bool>(values_.at(n)); }
int64_t Options::GetInt(const std::string& n) const { return std::get<int64_t>(values_.at(n)); }
double Options::GetNumber(const std::string& n) const {
  const auto& v = values_.at(n);
  if (const auto* i = std::get_if<int64_t>(&v)) return double(*i);
  return std::get<double>(v);
}
const std::string& Options::GetString(const std::string& n) const { return std::get<std::string>(values_.at(n)); }

std::string OptionValueToString(const OptionValue& v) {
  std::ostringstream os;
  std::visit([&](const auto& x) {
    using T = std::decay_t<decltype(x)>;
    if constexpr (std::is_same_v<T, bool>) os << (x ? "true" : "false");
    else if constexpr (std::is_same_v<T, std::string>) os << '"' << x << '"';
    else os << x;
  }, v);
  return os.str();
}

Result<Options> ResolveOptions(const std::vector<OptionSpec>& specs, const std::map<std::string, OptionValue>& given) {
  Options out;
  for (const auto& [name, value] : given) {
    const OptionSpec* spec = nullptr;
    for (const auto& s : specs) if (s.name == name) spec = &s;
    if (!spec) {
      std::string known;
      for (const auto& s : specs) known += (known.empty() ? "" : ", ") + s.name;
      return Status::InvalidArgument("unknown option '" + name + "' (known: " + (known.empty() ? "none" : known) + ")");
    }
    OptionValue v = value;
    const auto bad_type = [&, &name = name] {  // clang < 16 cannot capture a structured binding implicitly
      const char* article = spec->type == OptionType::kInt ? "an " : "a ";
      return Status::InvalidArgument("option '" + name + "' must be " + article + OptionTypeName(spec->type));
    };
    switch (spec->type) {
      case OptionType::kBool:
        if (!std::holds_alternative<bool>(v)) return bad_type();
        break;
      case OptionType::kInt: {
        if (!std::holds_alternative<int64_t>(v)) return bad_type();
        const double d = double(std::get<int64_t>(v));
        if (d < spec->min || d > spec->max)
          return Status::InvalidArgument("option '" + name + "' is out of range [" + IntBound(spec->min) + ", " +
                                         IntBound(spec->max) + "]");
        break;
      }
      case OptionType::kNumber: {
        double d;
        if (const auto* i = std::get_if<int64_t>(&v)) d = double(*i);
        else if (const auto* f = std::get_if<double>(&v)) d = *f;
        else return bad_type();
        if (!std::isfinite(d) || d < spec->min || d > spec->max) {
          std::ostringstream os;
          os << "option '" << name << "' is out of range [" << spec->min << ", " << spec->max << "]";
          return Status::InvalidArgument(os.str());
        }
        v = d;
        break;
      }
      case OptionType::kString: {
        if (!std::holds_alternative<std::string>(v)) return bad_type();
        if (!spec->choices.empty()) {
          bool found = false;
          for (const auto& c : spec->choices) found |= c == std::get<std::string>(v);
          if (!found) {
            std::string cs;
            for (const auto& c : spec->choices) cs += (cs.empty() ? "" : ", ") + c;
            return Status::InvalidArgument("option '" + name + "' must be one of: " + cs);
          }
        }
        break;
      }
    }
    out.Set(name, v);
  }
  for (const auto& s : specs)
    if (!out.Has(s.name)) out.Set(s.name, s.default_value);
  return out;
}

}  // namespace rmx::core
