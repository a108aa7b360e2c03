// rmxctl stats: counters (received, dropped by reason, published, ...) and per-learner figures.
#include "ctl.h"

namespace rmx::ctl {

Verb AddStats(CLI::App& app, Ctl& ctl) {
  Verb v;
  v.sub = app.add_subcommand("stats", "daemon counters and learner figures");
  v.run = [&ctl] {
    int rc;
    auto r = Call(ctl, "stats", Json::object(), &rc);
    if (!r.ok()) return rc;
    if (ctl.json) return PrintJson(*r), 0;
    const Json& s = *r;
    std::cout << "robot " << s["robot_id"].get<std::string>() << ", up " << Fmt(s["uptime_s"], 1) << " s, DDS domain "
              << s["domain"] << " (" << s["dds_config"].get<std::string>() << "), store " << s["store"].get<std::string>()
              << ", " << s["peers_alive"] << " peer(s) alive\n";
    // An older daemon does not send it.
    if (const std::string damage = s.value("store_damage", ""); !damage.empty())
      std::cout << "STORE DAMAGED: " << damage << " (nothing more is stored; see docs/operator-guide.md)\n";
    std::vector<std::vector<std::string>> rows;
    for (const auto& [k, val] : s["counters"].items()) rows.push_back({k, std::to_string(val.get<uint64_t>())});
    PrintTable({"COUNTER", "VALUE"}, rows);
    rows.clear();
    for (const auto& l : s["learners"]) {
      std::string figures;
      for (const auto& [k, val] : l["figures"].items()) figures += (figures.empty() ? "" : " ") + k + "=" + Fmt(val, 3);
      rows.push_back({l["name"], l["kind"], std::to_string(l["version"].get<uint64_t>()),
                      std::to_string(l["instances"].get<int64_t>()), figures});
    }
    std::cout << "\n";
    PrintTable({"LEARNER", "KIND", "VERSION", "INSTANCES", "FIGURES"}, rows);
    return 0;
  };
  return v;
}

}  // namespace rmx::ctl
