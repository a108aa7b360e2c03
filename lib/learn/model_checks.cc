#include "learn/model_checks.h"

namespace rmx::learn {

Status CheckKindAndSchema(const core::Model& model, std::string_view kind, uint32_t newest) {
  const std::string k(kind);
  if (model.kind != kind) {
    const bool vowel = !k.empty() && std::string_view("aeiou").find(k[0]) != std::string_view::npos;
    return Status::Unsupported("a '" + model.kind + "' model cannot be restored into " + (vowel ? "an " : "a ") + k +
                               " learner");
  }
  if (model.schema > newest)
    return Status::Unsupported(k + " schema " + std::to_string(model.schema) + " is newer than this build's " +
                               std::to_string(newest));
  if (model.schema < 1) return Status::Corrupt(k + " model has schema 0");
  return Status::Ok();
}

std::string JoinNames(const std::vector<std::string>& names) {
  std::string out = "{";
  for (size_t i = 0; i < names.size(); i++) out += (i ? "," : "") + names[i];
  return out + "}";
}

}  // namespace rmx::learn
