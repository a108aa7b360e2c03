#include "core/schema.h"

#include <regex>
#include <sstream>

#include "core/schema_json.h"

namespace rmx::core {
namespace {

const char* TypeName(SchemaNode::Type t) {
  switch (t) {
    case SchemaNode::Type::kString: return "string";
    case SchemaNode::Type::kInt: return "integer";
    case SchemaNode::Type::kNumber: return "number";
    case SchemaNode::Type::kBool: return "boolean";
    case SchemaNode::Type::kObject: return "object";
    case SchemaNode::Type::kMap: return "object";
    case SchemaNode::Type::kArray: return "array";
    case SchemaNode::Type::kAny: return "any";
  }
  return "?";
}

// Levenshtein distance, for "did you mean".
size_t EditDistance(const std::string& a, const std::string& b) {
  std::vector<size_t> row(b.size() + 1);
  for (size_t j = 0; j <= b.size(); j++) row[j] = j;
  for (size_t i = 1; i <= a.size(); i++) {
    size_t prev = row[0];
    row[0] = i;
    for (size_t j = 1; j <= b.size(); j++) {
      size_t cur = row[j];
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, prev + (a[i - 1] == b[j - 1] ? 0 : 1)});
      prev = cur;
    }
  }
  return row[b.size()];
}

std::string Join(const std::vector<std::string>& v) {
  std::string out;
  for (const auto& s : v) out += (out.empty() ? "" : ", ") + s;
  return out;
}

std::string Child(const std::string& path, const std::string& key) { return path.empty() ? key : path + "." + key; }

// A value as it may appear in a one-line message: JSON-quoted (a newline shows as \n, bytes that are not
// UTF-8 as U+FFFD) and cut to 60 characters with its length said.
std::string Quote(const std::string& v) {
  constexpr size_t kShown = 60;
  std::string q = Json(v.size() > kShown ? v.substr(0, kShown) : v).dump(-1, ' ', false, Json::error_handler_t::replace);
  if (v.size() > kShown) q += "... (" + std::to_string(v.size()) + " bytes)";
  return q;
}

Status Bad(const std::string& path, const std::string& what) {
  return Status::InvalidArgument((path.empty() ? "(top level)" : path) + ": " + what);
}

void Reference(const SchemaNode& n, const std::string& path, std::ostringstream& os) {
  if (!path.empty()) {
    std::string extra;
    if (!n.choices.empty()) extra += " One of: " + Join(n.choices) + ".";
    if ((n.type == SchemaNode::Type::kInt || n.type == SchemaNode::Type::kNumber) && n.min > -1e299) {
      std::ostringstream r;
      r << " Range " << n.min << " to " << n.max << ".";
      extra += r.str();
    }
    os << "| `" << path << "` | " << TypeName(n.type) << " | " << (n.required ? "yes" : "no") << " | "
       << (n.default_text.empty() ? "" : "`" + n.default_text + "`") << " | " << n.description << extra << " |\n";
  }
  if (n.type == SchemaNode::Type::kObject)
    for (const auto& [k, f] : n.fields) Reference(f, Child(path, k), os);
  if (n.type == SchemaNode::Type::kArray) Reference(n.element[0], path + "[]", os);
  if (n.type == SchemaNode::Type::kMap) Reference(n.element[0], path + ".<name>", os);
}

}  // namespace

Status ValidateJson(const Json& doc, const SchemaNode& n, const std::string& path) {
  using T = SchemaNode::Type;
  switch (n.type) {
    case T::kAny: return Status::Ok();
    case T::kString: {
      if (!doc.is_string()) return Bad(path, std::string("must be a string, not ") + doc.type_name());
      const std::string v = doc.get<std::string>();
      if (!n.choices.empty() && std::find(n.choices.begin(), n.choices.end(), v) == n.choices.end())
        return Bad(path, "unknown value " + Quote(v) + " (one of: " + Join(n.choices) + ")");
      if (!n.pattern.empty() && !std::regex_match(v, std::regex(n.pattern)))
        return Bad(path, Quote(v) + " does not match " + n.pattern);
      return Status::Ok();
    }
    case T::kInt:
    case T::kNumber: {
      if (n.type == T::kInt ? !doc.is_number_integer() : !doc.is_number())
        return Bad(path, std::string("must be ") + (n.type == T::kInt ? "an integer" : "a number") + ", not " +
                             (doc.is_number() ? "a fraction" : doc.type_name()));
      const double v = doc.get<double>();
      if (v < n.min || v > n.max) {
        std::ostringstream os;
        os << "value " << doc.dump() << " is out of range [" << n.min << ", " << n.max << "]";
        return Bad(path, os.str());
      }
      return Status::Ok();
    }
    case T::kBool:
      if (!doc.is_boolean()) return Bad(path, std::string("must be true or false, not ") + doc.type_name());
      return Status::Ok();
    case T::kArray: {
      if (!doc.is_array()) return Bad(path, std::string("must be an array, not ") + doc.type_name());
      for (size_t i = 0; i < doc.size(); i++)
        RMX_RETURN_IF_ERROR(ValidateJson(doc[i], n.element[0], path + "[" + std::to_string(i) + "]"));
      return Status::Ok();
    }
    case T::kMap: {
      if (!doc.is_object()) return Bad(path, std::string("must be an object, not ") + doc.type_name());
      for (const auto& [k, v] : doc.items()) RMX_RETURN_IF_ERROR(ValidateJson(v, n.element[0], Child(path, k)));
      return Status::Ok();
    }
    case T::kObject: {
      if (!doc.is_object()) return Bad(path, std::string("must be an object, not ") + doc.type_name());
      for (const auto& [k, v] : doc.items()) {
        const SchemaNode* f = nullptr;
        for (const auto& [fk, fn] : n.fields)
          if (fk == k) f = &fn;
        if (!f) {
          std::string best;
          size_t best_d = 3;
          for (const auto& [fk, fn] : n.fields) {
            size_t d = EditDistance(k, fk);
            if (d < best_d) best_d = d, best = fk;
          }
          return Bad(Child(path, k), "unknown key" + (best.empty() ? "" : " (did you mean \"" + best + "\"?)"));
        }
        RMX_RETURN_IF_ERROR(ValidateJson(v, *f, Child(path, k)));
      }
      for (const auto& [fk, fn] : n.fields)
        if (fn.required && !doc.contains(fk)) return Bad(Child(path, fk), "missing required field");
      return Status::Ok();
    }
  }
  return Status::Ok();
}

std::string SchemaReference(const SchemaNode& root) {
  std::ostringstream os;
  os << "| field | type | required | default | meaning |\n|---|---|---|---|---|\n";
  Reference(root, "", os);
  return os.str();
}

}  // namespace rmx::core
