// rmxctl transfers: the daemon's chunked model transfers — incoming ones in flight (bytes and chunks
// held of the total, rate over the last seconds, time left, state) and the last few finished or
// failed, and what it is sending to each requester. One table; --json gives the daemon's answer.
// RenderTransfers is also watch's TRANSFERS section (a progress line per transfer in flight).
#include <iostream>

#include "common/progress.h"
#include "ctl.h"

namespace rmx::ctl {
namespace {

std::string ModelName(const Json& t) {
  return t.value("owner", "") + "/" + t.value("learner", "") + "@" + std::to_string(t.value("version", uint64_t(0)));
}

tools::TransferProgress Progress(const Json& t) {
  tools::TransferProgress p;
  p.name = ModelName(t);
  p.held = t.value("bytes_held", uint64_t(0));
  p.total = t.value("bytes_total", uint64_t(0));
  p.bytes_per_s = t.value("bytes_per_s", 0.0);
  p.eta_s = t["eta_s"].is_number() ? t["eta_s"].get<double>() : -1;
  p.state = t.value("state", "");
  return p;
}

bool InFlight(const Json& t) { return t.value("finished_ms", int64_t(0)) == 0; }

// "done: 64.0 MB in 8.1 s (7.9 MB/s)" / "failed after 12.0 of 64.0 MB: reason"
std::string Outcome(const Json& t) {
  const double s = double(t.value("finished_ms", int64_t(0)) - t.value("started_ms", int64_t(0))) / 1000.0;
  const double held = double(t.value("bytes_held", uint64_t(0))), total = double(t.value("bytes_total", uint64_t(0)));
  if (t.value("state", "") == "done")
    return "done: " + tools::Megabytes(total) + " in " + Fmt(s, 1) + " s (" + Fmt(t.value("bytes_per_s", 0.0) / 1e6, 1) +
           " MB/s" + (t.value("bytes_reused", uint64_t(0)) ? ", " + tools::Megabytes(double(t["bytes_reused"].get<uint64_t>())) + " were already held" : "") + ")";
  return "failed after " + Fmt(held / 1e6, 1) + " of " + tools::Megabytes(total) + ": " + t.value("reason", "");
}

}  // namespace

void RenderTransfers(std::ostream& os, const Json& report) {
  const Json& in = report.contains("incoming") ? report["incoming"] : Json::array();
  const Json& out = report.contains("outgoing") ? report["outgoing"] : Json::array();
  os << "TRANSFERS (" << report.value("in_flight", 0) << " in flight)\n";
  bool any = false;
  for (const auto& t : in)
    if (InFlight(t)) os << "  " << tools::TransferLine(Progress(t)) << "\n", any = true;
  for (const auto& t : in)
    if (!InFlight(t)) os << "  " << ModelName(t) << " " << Outcome(t) << ", " << Ago(t["finished_ms"]) << "\n", any = true;
  for (const auto& s : out) {
    os << "  sending " << s.value("model", "") << " to " << s.value("requester", "") << ": "
       << s.value("chunks_sent", uint64_t(0)) << " chunk(s) ("
       << tools::Megabytes(double(s.value("bytes_sent", uint64_t(0)))) << ") sent, " << s.value("chunks_queued", uint64_t(0))
       << " queued, last sent " << Ago(s.value("last_sent_ms", int64_t(0))) << "\n";
    any = true;
  }
  if (!any) os << "  (none)\n";
}

Verb AddTransfers(CLI::App& app, Ctl& ctl) {
  Verb v;
  v.sub = app.add_subcommand("transfers", "chunked model transfers: in flight (progress, rate, time left), recent, sent");
  v.run = [&ctl] {
    int rc;
    auto r = Call(ctl, "transfers", Json::object(), &rc);
    if (!r.ok()) {
      if (r.status().message().find("unknown verb") != std::string::npos)
        std::fprintf(stderr, "rmxctl: this rmxd is older than the 'transfers' verb; update it to see transfers\n");
      return rc;
    }
    if (ctl.json) return PrintJson(*r), 0;
    const Json& doc = *r;
    std::cout << "robot " << doc.value("robot_id", "") << ": " << doc.value("in_flight", 0)
              << " incoming transfer(s) in flight\n\nINCOMING\n";
    std::vector<std::vector<std::string>> rows;
    for (const auto& t : doc["incoming"]) {
      const tools::TransferProgress p = Progress(t);
      const double f = p.total ? double(p.held) / double(p.total) : 1.0;
      const bool flying = InFlight(t);
      rows.push_back({ModelName(t), t.value("kind", ""), p.state, tools::Bar(f, 20) + " " + Fmt(100 * f, 1) + "%",
                      Fmt(double(p.held) / 1e6, 1) + "/" + Fmt(double(p.total) / 1e6, 1) + " MB",
                      std::to_string(t.value("chunks_held", uint64_t(0))) + "/" +
                          std::to_string(t.value("chunks_total", uint64_t(0))),
                      Fmt(p.bytes_per_s / 1e6, 1) + " MB/s" + (flying ? "" : " avg"),
                      p.eta_s < 0 ? "?" : tools::Progress::Duration(p.eta_s), Ago(t.value("started_ms", int64_t(0))),
                      Ago(t.value("last_progress_ms", int64_t(0))), flying ? "" : Ago(t.value("finished_ms", int64_t(0))),
                      t.value("reason", "")});
    }
    PrintTable({"MODEL", "KIND", "STATE", "PROGRESS", "HELD", "CHUNKS", "RATE", "ETA", "STARTED", "LAST CHUNK",
                "FINISHED", "REASON"},
               rows);
    std::cout << "\nOUTGOING\n";
    rows.clear();
    for (const auto& s : doc["outgoing"])
      rows.push_back({s.value("requester", ""), s.value("model", ""),
                      std::to_string(s.value("chunks_sent", uint64_t(0))) + " (" +
                          tools::Megabytes(double(s.value("bytes_sent", uint64_t(0)))) + ")",
                      std::to_string(s.value("chunks_queued", uint64_t(0))) + " (" +
                          tools::Megabytes(double(s.value("bytes_queued", uint64_t(0)))) + ")",
                      Ago(s.value("last_request_ms", int64_t(0))), Ago(s.value("last_sent_ms", int64_t(0)))});
    PrintTable({"REQUESTER", "MODEL", "SENT", "QUEUED", "LAST REQUEST", "LAST SENT"}, rows);
    if (doc.contains("chunk_store")) {  // older daemons do not report it
      const Json& cs = doc["chunk_store"];
      const int64_t keep = cs.value("retention_s", int64_t(0));
      std::cout << "\nCHUNK STORE\n  " << cs.value("chunks", int64_t(0)) << " chunk(s), "
                << tools::Megabytes(double(cs.value("bytes", uint64_t(0))))
                << (keep > 0 ? ", each deleted once unused for " +
                                   (keep >= 86400 ? Fmt(double(keep) / 86400, 1) + " days"
                                                  : tools::Progress::Duration(double(keep)))
                             : std::string(", kept (transfer.chunk_retention_s = 0)"))
                << "\n";
    }
    return 0;
  };
  return v;
}

}  // namespace rmx::ctl
