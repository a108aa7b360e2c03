// rmxctl watch: a live view of one daemon — its peers, models (own and received, newest first),
// agreed mappings and shared-context evidence, and its counters with what changed since the last
// refresh (models received and published, merges, memberships: the transfers that went through),
// and a progress line per chunked transfer in flight (bar, percent, MB/s, time left).
// On a terminal the view is redrawn in place (ANSI); --once prints one view; --json prints one JSON
// document per refresh (one per line; pretty with --once).
#include <unistd.h>

#include <chrono>
#include <ctime>
#include <sstream>
#include <thread>

#include "ctl.h"
#include "net/client.h"

namespace rmx::ctl {
namespace {

struct Frame {
  bool ok = false;
  std::string error;
  Json stats, peers, models, mappings;
};

Frame Fetch(net::Client& client, const Ctl& ctl) {
  Frame f;
  int rc = 0;
  auto stats = Call(client, ctl, "stats", Json::object(), &rc);
  if (!stats.ok()) return f.error = stats.status().message(), f;
  auto peers = Call(client, ctl, "peers", Json::object(), &rc);
  if (!peers.ok()) return f.error = peers.status().message(), f;
  auto models = Call(client, ctl, "models", Json::object(), &rc);
  if (!models.ok()) return f.error = models.status().message(), f;
  auto mappings = Call(client, ctl, "mappings", Json::object(), &rc);
  if (!mappings.ok()) return f.error = mappings.status().message(), f;
  f.ok = true;
  f.stats = std::move(*stats);
  f.peers = std::move((*peers)["peers"]);
  f.models = std::move((*models)["models"]);
  f.mappings = std::move(*mappings);
  return f;
}

int64_t NowMs() {
  return std::chrono::duration_cast<std::chrono::milliseconds>(std::chrono::system_clock::now().time_since_epoch()).count();
}

std::string Clock() {
  std::time_t t = std::time(nullptr);
  char buf[16];
  std::strftime(buf, sizeof buf, "%H:%M:%S", std::localtime(&t));
  return buf;
}

// Counter changes since the previous frame (all counters on the first).
Json Deltas(const Json& now, const Json& before) {
  Json d = Json::object();
  for (const auto& [k, v] : now["counters"].items()) {
    const uint64_t prev = before.is_object() && before["counters"].contains(k) ? before["counters"][k].get<uint64_t>() : 0;
    if (v.get<uint64_t>() != prev) d[k] = int64_t(v.get<uint64_t>() - prev);
  }
  return d;
}

std::string Render(const Frame& f, const Json& deltas, double interval_s, bool live) {
  std::ostringstream os;
  const Json& s = f.stats;
  os << "rmx watch: " << s["robot_id"].get<std::string>() << "  up " << Fmt(s["uptime_s"], 1) << " s  domain "
     << s["domain"] << " (" << s["dds_config"].get<std::string>() << ")  " << Clock();
  if (live) os << "  every " << Fmt(interval_s, 1) << " s, Ctrl-C quits";
  os << "\n\nPEERS (" << s["peers_alive"] << " alive)\n";
  std::vector<std::vector<std::string>> rows;
  for (const auto& p : f.peers) {
    std::string learners;
    for (const auto& l : p["learners"]) learners += (learners.empty() ? "" : ",") + l["name"].get<std::string>();
    std::string alive = p["alive"].get<bool>() ? "yes" : "no";
    if (!p["alive"].get<bool>() && !p["gone"].get<std::string>().empty()) alive += " (" + p["gone"].get<std::string>() + ")";
    rows.push_back({p["robot_id"], alive, p["software"], Ago(p["last_change_ms"]), learners});
  }
  PrintTable(os, {"ROBOT", "ALIVE", "SOFTWARE", "CHANGED", "LEARNERS"}, rows);

  // Chunked transfers: a progress line each while in flight (daemons before the transfers verb
  // have no `transfers` in stats: the section is left out).
  if (s.contains("transfers")) {
    os << "\n";
    RenderTransfers(os, s["transfers"]);
  }

  // Newest first: what just arrived or was just trained is on top.
  std::vector<Json> models(f.models.begin(), f.models.end());
  std::stable_sort(models.begin(), models.end(), [](const Json& a, const Json& b) {
    return a.value("stored_at_ms", int64_t(0)) > b.value("stored_at_ms", int64_t(0));
  });
  os << "\nMODELS (" << models.size() << ", newest first)\n";
  rows.clear();
  for (const auto& m : models)
    rows.push_back({m["owner"].get<std::string>() + "/" + m["learner"].get<std::string>(), m["kind"],
                    std::to_string(m["version"].get<uint64_t>()), std::to_string(m["bytes"].get<uint64_t>()), m["status"],
                    Ago(m.value("stored_at_ms", int64_t(0)))});
  PrintTable(os, {"MODEL", "KIND", "VERSION", "BYTES", "STATUS", "STORED"}, rows);

  os << "\nMAPPINGS\n";
  rows.clear();
  for (const auto& m : f.mappings["mappings"])
    rows.push_back({m["peer"], m["kind"], std::to_string(m["version"].get<uint64_t>()), std::to_string(m["pairs"].size()),
                    std::to_string(m["samples"].get<int64_t>())});
  PrintTable(os, {"PEER", "KIND", "VERSION", "PAIRS", "SAMPLES"}, rows);
  os << "shared context: " << f.mappings["own_observations"] << " own observation(s)";
  for (const auto& p : f.mappings["peer_observations"])
    os << ", " << p["peer"].get<std::string>() << " " << p["observations"];
  os << "\n\nCOUNTERS (change since the last refresh)\n";
  rows.clear();
  for (const auto& [k, v] : s["counters"].items()) {
    std::string change = deltas.contains(k) ? "+" + std::to_string(deltas[k].get<int64_t>()) : "";
    rows.push_back({k, std::to_string(v.get<uint64_t>()), change});
  }
  PrintTable(os, {"COUNTER", "VALUE", "CHANGE"}, rows);
  return os.str();
}

// Redraws `text` over the previous view: cursor home, each line cleared to its end, the rest erased.
void DrawInPlace(const std::string& text, bool first) {
  std::string out = first ? "\x1b[2J\x1b[H" : "\x1b[H";
  std::istringstream lines(text);
  for (std::string l; std::getline(lines, l);) out += l + "\x1b[K\n";
  out += "\x1b[J";
  std::cout << out << std::flush;
}

}  // namespace

Verb AddWatch(CLI::App& app, Ctl& ctl) {
  struct Opts {
    double interval = 2.0;
    bool once = false;
    int count = 0;
  };
  auto o = std::make_shared<Opts>();
  Verb v;
  v.sub = app.add_subcommand("watch", "live view of peers, models, mappings and transfers (refreshed in place)");
  v.sub->add_option("--interval", o->interval, "seconds between refreshes")->check(CLI::Range(0.2, 3600.0))->capture_default_str();
  v.sub->add_flag("--once", o->once, "print one view and exit");
  v.sub->add_option("--count", o->count, "stop after this many refreshes (0 = until Ctrl-C)")->check(CLI::NonNegativeNumber);
  v.run = [&ctl, o] {
    auto client = OpenClient(ctl);
    if (!client.ok()) return 1;
    const int count = o->once ? 1 : o->count;
    const bool tty = !ctl.json && !o->once && isatty(STDOUT_FILENO);
    Ctl pinned = ctl;
    Json previous;
    bool answered = false;
    for (int i = 0; count == 0 || i < count; i++) {
      const auto t0 = std::chrono::steady_clock::now();
      Frame f = Fetch(**client, pinned);
      if (!f.ok && o->once) return 1;  // Call printed why
      if (f.ok && pinned.robot.empty()) pinned.robot = f.stats["robot_id"];  // stay on the daemon that answered
      const Json deltas = f.ok ? Deltas(f.stats, previous) : Json::object();
      if (ctl.json) {
        Json doc = {{"time_ms", NowMs()}, {"ok", f.ok}};
        if (f.ok) {
          doc.update({{"robot_id", f.stats["robot_id"]}, {"stats", f.stats}, {"peers", f.peers}, {"models", f.models},
                      {"mappings", f.mappings["mappings"]}, {"own_observations", f.mappings["own_observations"]},
                      {"peer_observations", f.mappings["peer_observations"]}, {"changes", deltas},
                      {"transfers", f.stats.value("transfers", Json::object())}});
        } else {
          doc["error"] = f.error;
        }
        if (o->once) PrintJson(doc);
        else std::cout << DumpJson(doc) << "\n" << std::flush;
      } else {
        const std::string text = f.ok ? Render(f, deltas, o->interval, !o->once)
                                      : "rmx watch: no answer (" + f.error + "), " + Clock() + ", retrying\n";
        if (tty) DrawInPlace(text, i == 0);
        else std::cout << (i ? "\n" : "") << text << std::flush;
      }
      if (f.ok) previous = f.stats, answered = true;
      if (count != 0 && i + 1 >= count) break;
      std::this_thread::sleep_until(t0 + std::chrono::milliseconds(int64_t(o->interval * 1000)));
    }
    return answered ? 0 : 1;  // a bounded watch in which no daemon ever answered failed
  };
  return v;
}

}  // namespace rmx::ctl
