// rmxctl predict LEARNER FILE: each row's prediction, its certainty and which model answered (the
// learner's own, or a merged teacher's).
#include <cmath>

#include "ctl.h"

namespace rmx::ctl {

Verb AddPredict(CLI::App& app, Ctl& ctl) {
  Verb v;
  auto learner = std::make_shared<std::string>();
  auto file = std::make_shared<std::string>();
  auto limit = std::make_shared<long>(50);
  v.sub = app.add_subcommand("predict", "predict rows of a CSV (same format as ingest; labels are ignored)");
  v.sub->add_option("LEARNER", *learner, "learner name")->required();
  v.sub->add_option("FILE", *file, "CSV file")->required();
  v.sub->add_option("--limit", *limit, "rows shown in the table (all in --json)")->capture_default_str();
  v.run = [&ctl, learner, file, limit] {
    Json skipped;
    auto args = CsvArgs(ctl, *file, &skipped);
    if (!args.ok()) return std::fprintf(stderr, "rmxctl: %s\n", args.status().message().c_str()), 2;
    (*args)["learner"] = *learner;
    int rc;
    auto r = Call(ctl, "predict", *args, &rc);
    if (!r.ok()) return rc;
    (*r)["skipped"] = skipped;
    if (ctl.json) return PrintJson(*r), 0;
    std::vector<std::vector<std::string>> rows;
    long own = 0, teacher = 0, failed = 0;
    for (const auto& p : (*r)["predictions"]) {
      if (p.contains("error")) {
        failed++;
        if (long(rows.size()) < *limit) rows.push_back({p["context_id"], "-", "-", "error: " + p["error"].get<std::string>()});
        continue;
      }
      const std::string by = p["answered_by"];
      (by == "teacher" ? teacher : own)++;
      const std::string value = p["label"].get<std::string>().empty() ? Fmt(p["value"], 4) : p["label"].get<std::string>();
      if (long(rows.size()) < *limit) rows.push_back({p["context_id"], value, Fmt(p["certainty"]), by});
    }
    PrintTable({"CONTEXT", "PREDICTION", "CERTAINTY", "ANSWERED BY"}, rows);
    std::cout << (*r)["predictions"].size() << " rows: own model " << own << ", teacher " << teacher
              << ", not predictable " << failed << "\n";
    return 0;
  };
  return v;
}

}  // namespace rmx::ctl
