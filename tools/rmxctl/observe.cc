// rmxctl observe FILE: shared-context observations (raw readings with a context_id per row); the
// daemon scores them with its property learners, keeps them and publishes them on rmx/Membership.
#include "ctl.h"

namespace rmx::ctl {

Verb AddObserve(CLI::App& app, Ctl& ctl) {
  Verb v;
  auto file = std::make_shared<std::string>();
  v.sub = app.add_subcommand("observe", "share observations of shared context (CSV: raw readings, label, context_id)");
  v.sub->add_option("FILE", *file, "CSV file; the label column may be empty")->required();
  v.run = [&ctl, file] {
    Json skipped;
    auto args = CsvArgs(ctl, *file, &skipped);
    if (!args.ok()) return std::fprintf(stderr, "rmxctl: %s\n", args.status().message().c_str()), 2;
    int rc;
    auto r = Call(ctl, "observe", *args, &rc);
    if (!r.ok()) return rc;
    (*r)["skipped"] = skipped;
    if (ctl.json) return PrintJson(*r), 0;
    std::cout << (*r)["robot_id"].get<std::string>() << " observed " << (*r)["observed"] << " shared-context instance(s), published "
              << (*r)["published"] << " membership sample(s) over " << (*r)["properties"].size() << " properties\n";
    return 0;
  };
  return v;
}

}  // namespace rmx::ctl
