// rmxctl eval LEARNER PATH: accuracy and per-class precision / recall on a labelled CSV or image
// folder; for a regressor (labels are numbers) MSE and MAE, and which model answered.
#include <filesystem>

#include "ctl.h"

namespace rmx::ctl {

Verb AddEval(CLI::App& app, Ctl& ctl) {
  Verb v;
  auto learner = std::make_shared<std::string>();
  auto file = std::make_shared<std::string>();
  auto size = std::make_shared<std::string>();
  v.sub = app.add_subcommand("eval", "evaluate a learner on a labelled CSV or image folder (same formats as ingest)");
  v.sub->add_option("LEARNER", *learner, "learner name")->required();
  v.sub->add_option("PATH", *file, "CSV file or image folder")->required();
  v.sub->add_option("--size", *size, "images: the expected WxH (default: the first readable image's)");
  v.run = [&ctl, learner, file, size] {
    Json skipped;
    Result<Json> args = Status::InvalidArgument("");
    std::error_code ec;
    if (std::filesystem::is_directory(*file, ec)) {
      int w, h;
      if (!ParseSize(*size, &w, &h)) return std::fprintf(stderr, "rmxctl: --size wants WxH, e.g. 32x32\n"), 2;
      auto batches = ImageArgs(*file, w, h, 1L << 30, &skipped);  // one batch: the report covers every image
      if (!batches.ok()) return std::fprintf(stderr, "rmxctl: %s\n", batches.status().message().c_str()), 2;
      args = batches->front();
    } else {
      args = CsvArgs(ctl, *file, &skipped);
    }
    if (!args.ok()) return std::fprintf(stderr, "rmxctl: %s\n", args.status().message().c_str()), 2;
    (*args)["learner"] = *learner;
    int rc;
    auto r = Call(ctl, "eval", *args, &rc);
    if (!r.ok()) return rc;
    (*r)["skipped"] = skipped;
    if (ctl.json) return PrintJson(*r), 0;
    if (r->value("task", "") == "regression") {
      const Json& by = (*r)["answered_by"];
      std::cout << *learner << " on " << (*r)["robot_id"].get<std::string>() << ": MSE " << Fmt((*r)["mse"], 4)
                << ", MAE " << Fmt((*r)["mae"], 4) << " over " << (*r)["evaluated"] << " of " << (*r)["total"]
                << " rows (" << (*r)["unlabelled"] << " unlabelled, " << (*r)["failed"] << " not predictable); answered by own model "
                << by["own"] << ", by teacher " << by["teacher"] << "\n";
      return 0;
    }
    std::cout << *learner << " on " << (*r)["robot_id"].get<std::string>() << ": accuracy " << Fmt((*r)["accuracy"])
              << " (" << (*r)["correct"] << " of " << (*r)["total"] << ")\n";
    std::vector<std::vector<std::string>> rows;
    for (const auto& c : (*r)["classes"])
      rows.push_back({c["label"], std::to_string(c["support"].get<int64_t>()), Fmt(c["precision"]), Fmt(c["recall"]), Fmt(c["f1"])});
    PrintTable({"CLASS", "SUPPORT", "PRECISION", "RECALL", "F1"}, rows);
    return 0;
  };
  return v;
}

}  // namespace rmx::ctl
