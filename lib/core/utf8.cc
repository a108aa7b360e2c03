#include "core/utf8.h"

namespace rmx::core {
namespace {

// The path of the first string of `j` that is not UTF-8, appended to `path`; false when all are.
bool FindBad(const nlohmann::json& j, std::string* path) {
  if (j.is_string()) return !IsUtf8(j.get_ref<const std::string&>());
  if (j.is_array()) {
    for (size_t i = 0; i < j.size(); i++) {
      std::string sub = *path + "[" + std::to_string(i) + "]";
      if (FindBad(j[i], &sub)) return *path = sub, true;
    }
  } else if (j.is_object()) {
    for (auto it = j.begin(); it != j.end(); ++it) {
      if (!IsUtf8(it.key())) return *path += (path->empty() ? "" : ".") + std::string("(a key)"), true;
      std::string sub = *path + (path->empty() ? "" : ".") + it.key();
      if (FindBad(it.value(), &sub)) return *path = sub, true;
    }
  }
  return false;
}

}  // namespace

bool IsUtf8(const std::string& s) {
  try {
    (void)nlohmann::json(s).dump();
    return true;
  } catch (const nlohmann::json::type_error&) {  // 316: invalid UTF-8 byte
    return false;
  }
}

Status CheckUtf8(const nlohmann::json& doc, const std::string& what) {
  std::string path;
  if (!FindBad(doc, &path)) return Status::Ok();
  return Status::InvalidArgument(what + ": " + (path.empty() ? "the value" : path) + " is not valid UTF-8");
}

}  // namespace rmx::core
