// rmxctl: query and drive an rmx daemon over DDS. main only parses and dispatches; each verb lives in
// its own file. Exit codes: 0 ok, 1 no daemon answered or a runtime failure, 2 usage error.
#include "ctl.h"

int main(int argc, char** argv) {
  using namespace rmx::ctl;
  CLI::App app{"rmxctl: query and drive rmx robot daemons over DDS"};
  app.require_subcommand(1);
  app.fallthrough();
  Ctl ctl;
  app.add_option("--robot", ctl.robot, "target robot id (default: the first daemon that answers)");
  app.add_option("--domain", ctl.domain, "DDS domain id")->check(CLI::Range(0, 232))->capture_default_str();
  app.add_option("--timeout", ctl.timeout_s, "seconds to wait for an answer")->check(CLI::PositiveNumber)->capture_default_str();
  app.add_option("--dds-config", ctl.dds_config, "Cyclone DDS XML (default: CYCLONEDDS_URI, else built-in loopback)");
  app.add_flag("--json", ctl.json, "print one JSON document on stdout");
  // The target daemon's limits.csv_line_bytes / csv_field_bytes are its own; these bound what rmxctl holds.
  app.add_option("--csv-line-bytes", ctl.csv.line_bytes, "longest CSV line read; a longer one is skipped unread")
      ->check(CLI::Range(uint64_t(1024), uint64_t(2000000000)))->capture_default_str();
  app.add_option("--csv-field-bytes", ctl.csv.field_bytes, "longest CSV cell; its row is skipped")
      ->check(CLI::Range(uint64_t(16), uint64_t(2000000000)))->capture_default_str();
  const Verb verbs[] = {AddPeers(app, ctl), AddModels(app, ctl), AddShow(app, ctl), AddStats(app, ctl),
                        AddTrain(app, ctl), AddPublish(app, ctl), AddIngest(app, ctl), AddEval(app, ctl),
                        AddObserve(app, ctl), AddNegotiate(app, ctl), AddMappings(app, ctl),
                        AddWatch(app, ctl), AddLineage(app, ctl), AddPlot(app, ctl), AddTeach(app, ctl),
                        AddPredict(app, ctl), AddTransfers(app, ctl)};
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : 2;
  }
  for (const Verb& v : verbs)
    if (v.sub->parsed()) return v.run();
  return 2;
}
