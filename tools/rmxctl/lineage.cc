// rmxctl lineage MODEL: which robots, mappings and model versions a model rests on. Walks the
// provenance of each version the daemon holds (merge sources, with the mapping each came through, and
// the input learners' versions it was built over), as a tree, then lists the robots, mappings and
// versions found.
#include <set>

#include "ctl.h"
#include "net/client.h"

namespace rmx::ctl {
namespace {

struct Walk {
  net::Client& client;
  const Ctl& ctl;
  Json mappings;                 // the daemon's agreed mappings
  std::set<std::string> robots, versions, used_mappings;
  int max_depth;
  int rc = 0;

  // "owner:kind@version" as core::Mapping::Id() writes it; null when the daemon holds no such mapping.
  Json FindMapping(const std::string& id) const {
    for (const auto& m : mappings)
      if (m["peer"].get<std::string>() + ":" + m["kind"].get<std::string>() + "@" + std::to_string(m["version"].get<uint64_t>()) == id)
        return m;
    return nullptr;
  }

  // One node: the model `ref` (owner/learner@version) and, below it, what it rests on.
  Json Node(const std::string& ref, const std::string& relation, int depth, std::set<std::string>& path) {
    Json node = {{"model", ref}, {"relation", relation}};
    int call_rc = 0;
    auto r = Call(client, ctl, "show", {{"model", ref}}, &call_rc);
    if (!r.ok()) {
      if (call_rc != 2) rc = call_rc;  // "not held" is an answer; no daemon is not
      node["held"] = false;
      return node;
    }
    const Json& m = *r;
    const std::string id = m["owner"].get<std::string>() + "/" + m["learner"].get<std::string>() + "@" +
                           std::to_string(m["version"].get<uint64_t>());
    node["model"] = id;
    node["held"] = true;
    for (const char* k : {"owner", "learner", "kind", "version", "status"}) node[k] = m[k];
    robots.insert(m["owner"].get<std::string>());
    versions.insert(id);
    if (!m.contains("provenance")) return node;
    node["depth"] = m["provenance"]["depth"];
    node["notes"] = m["provenance"]["notes"];
    node["rests_on"] = Json::array();
    if (path.count(id) || depth >= max_depth) {
      node["truncated"] = true;
      return node;
    }
    path.insert(id);
    for (const auto& s : m["provenance"]["sources"]) {
      const std::string src = s["owner"].get<std::string>() + "/" + s["learner"].get<std::string>() + "@" +
                              std::to_string(s["version"].get<uint64_t>());
      Json child = Node(src, "merged from", depth + 1, path);
      const std::string mid = s["mapping"];
      if (!mid.empty()) {
        child["mapping"] = mid;
        used_mappings.insert(mid);
        if (Json agreed = FindMapping(mid); !agreed.is_null()) child["mapping_pairs"] = agreed["pairs"];
      }
      node["rests_on"].push_back(child);
    }
    // Input learners (inputs_from) the daemon recorded when it stored this version.
    if (const auto& notes = m["provenance"]["notes"]; notes.contains("inputs")) {
      std::string list = notes["inputs"];
      for (size_t b = 0; b < list.size();) {
        size_t e = list.find(',', b);
        if (e == std::string::npos) e = list.size();
        if (e > b) node["rests_on"].push_back(Node(list.substr(b, e - b), "input", depth + 1, path));
        b = e + 1;
      }
    }
    path.erase(id);
    return node;
  }
};

void PrintNode(const Json& n, const std::string& prefix, bool last, bool root) {
  std::string line = root ? "" : prefix + (last ? "└─ " : "├─ ") + n["relation"].get<std::string>() + " ";
  line += n["model"].get<std::string>();
  if (!n["held"].get<bool>()) {
    line += "  (not held by this daemon)";
  } else {
    line += "  " + n["kind"].get<std::string>() + "  " + n["status"].get<std::string>();
    if (n.contains("mapping")) {
      line += "  via mapping " + n["mapping"].get<std::string>();
      if (n.contains("mapping_pairs")) line += " (" + std::to_string(n["mapping_pairs"].size()) + " pairs)";
      else line += " (not held)";
    }
    if (n.contains("notes"))
      for (const char* k : {"verified", "merge_mode", "mapped_features"})
        if (n["notes"].contains(k)) line += "  " + std::string(k) + "=" + n["notes"][k].get<std::string>();
    if (n.value("truncated", false)) line += "  ...";
  }
  std::cout << line << "\n";
  if (!n.contains("rests_on")) return;
  const std::string next = root ? "" : prefix + (last ? "   " : "│  ");
  for (size_t i = 0; i < n["rests_on"].size(); i++) PrintNode(n["rests_on"][i], next, i + 1 == n["rests_on"].size(), false);
}

std::string Join(const std::set<std::string>& s) {
  std::string out;
  for (const auto& x : s) out += (out.empty() ? "" : ", ") + x;
  return out.empty() ? "(none)" : out;
}

}  // namespace

Verb AddLineage(CLI::App& app, Ctl& ctl) {
  Verb v;
  auto model = std::make_shared<std::string>();
  auto depth = std::make_shared<int>(16);
  v.sub = app.add_subcommand("lineage", "which robots, mappings and versions a model rests on");
  v.sub->add_option("MODEL", *model, "learner, owner/learner or owner/learner@version")->required();
  v.sub->add_option("--max-depth", *depth, "stop after this many hops")->check(CLI::Range(1, 1000))->capture_default_str();
  v.run = [&ctl, model, depth] {
    int rc = 0;
    auto client = OpenClient(ctl);
    if (!client.ok()) return 1;
    Ctl pinned = ctl;
    auto mappings = Call(**client, ctl, "mappings", Json::object(), &rc);
    if (!mappings.ok()) return rc;
    pinned.robot = (*mappings)["robot_id"];  // every call goes to the daemon that answered first
    Walk w{**client, pinned, (*mappings)["mappings"], {}, {}, {}, *depth};
    std::set<std::string> path;
    Json root = w.Node(*model, "", 0, path);
    if (w.rc) return w.rc;
    if (!root["held"].get<bool>()) {
      std::fprintf(stderr, "rmxctl: %s holds no model %s\n", pinned.robot.c_str(), model->c_str());
      return 2;
    }
    Json used = Json::array();
    for (const auto& id : w.used_mappings) {
      Json m = w.FindMapping(id);
      used.push_back({{"id", id}, {"held", !m.is_null()}, {"pairs", m.is_null() ? Json::object() : m["pairs"]}});
    }
    if (ctl.json)
      return PrintJson({{"robot_id", pinned.robot}, {"model", root["model"]}, {"tree", root}, {"robots", w.robots},
                        {"mappings", used}, {"versions", w.versions}}),
             0;
    std::cout << "lineage of " << root["model"].get<std::string>() << ", as " << pinned.robot << " holds it:\n";
    PrintNode(root, "", true, true);
    std::cout << "robots:   " << Join(w.robots) << "\nmappings: " << Join(w.used_mappings) << "\n";
    for (const auto& m : used) {
      if (!m["held"].get<bool>()) continue;
      std::string pairs;
      for (const auto& [theirs, ours] : m["pairs"].items()) pairs += (pairs.empty() ? "" : ", ") + theirs + "->" + ours.get<std::string>();
      std::cout << "  " << m["id"].get<std::string>() << ": " << pairs << "\n";
    }
    std::cout << "versions: " << Join(w.versions) << "\n";
    return 0;
  };
  return v;
}

}  // namespace rmx::ctl
