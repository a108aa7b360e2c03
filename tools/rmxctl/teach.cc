// rmxctl teach LEARNER: label the learner's shared-context observations and publish the labels on
// rmx/Label (chained learning: students that name this robot as teacher train on them).
#include "ctl.h"

namespace rmx::ctl {

Verb AddTeach(CLI::App& app, Ctl& ctl) {
  Verb v;
  auto learner = std::make_shared<std::string>();
  v.sub = app.add_subcommand("teach", "label the learner's shared-context observations and publish the labels (rmx/Label)");
  v.sub->add_option("LEARNER", *learner, "learner name")->required();
  v.run = [&ctl, learner] {
    int rc;
    auto r = Call(ctl, "teach", {{"learner", *learner}}, &rc);
    if (!r.ok()) return rc;
    if (ctl.json) return PrintJson(*r), 0;
    std::cout << (*r)["robot_id"].get<std::string>() << " published " << (*r)["published"] << " label(s) from " << *learner
              << "@" << (*r)["version"] << " (depth " << (*r)["depth"] << ")";
    if ((*r)["failed"].get<long>() > 0) std::cout << "; " << (*r)["failed"] << " observation(s) could not be labelled";
    std::cout << "\n";
    std::vector<std::vector<std::string>> rows;
    for (const auto& [label, n] : (*r)["labels"].items()) rows.push_back({label, std::to_string(n.get<long>())});
    PrintTable({"LABEL", "COUNT"}, rows);
    return 0;
  };
  return v;
}

}  // namespace rmx::ctl
