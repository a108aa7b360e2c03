// rmx-revoke: the team CA withdraws robots. Signs a revocation list with the CA's key (from the
// make-team.sh directory) and publishes it on rmx/Revocation; every daemon that trusts the CA verifies
// it, refuses the revoked robots' models and messages from then on, stores it and republishes it.
// Exit codes: 0 published (and acknowledged by the readers that matched), 1 failure, 2 usage error.
#include <CLI/CLI.hpp>
#include <chrono>
#include <cstdio>
#include <thread>

#include "common/announce_waiter.h"
#include "core/signature.h"
#include "net/bus.h"

using namespace rmx;

int main(int argc, char** argv) {
  CLI::App app{"rmx-revoke: publish a revocation list signed by the team CA"};
  std::string team_dir, wait_for, dds_config;
  std::vector<std::string> revoked;
  int domain = 0, timeout_ms = 10000, linger_ms = 2000;
  uint64_t serial = uint64_t(std::chrono::duration_cast<std::chrono::milliseconds>(
                                 std::chrono::system_clock::now().time_since_epoch()).count());
  app.add_option("--team-dir", team_dir, "make-team.sh directory (ca.pem, ca.key)")->required();
  app.add_option("--revoke", revoked, "robot ids to revoke (none: a list that revokes nobody)");
  app.add_option("--serial", serial, "list serial; a daemon adopts only a higher one (default: now in ms)");
  app.add_option("--domain", domain, "DDS domain id")->check(CLI::Range(0, 230));
  app.add_option("--dds-config", dds_config, "Cyclone DDS XML (default: built-in loopback)");
  app.add_option("--wait-for", wait_for, "publish once this robot has announced itself and its daemon's revocation reader is matched");
  app.add_option("--timeout-ms", timeout_ms, "how long to wait for the robot and the acknowledgements");
  app.add_option("--linger-ms", linger_ms, "stay this long after publishing, for readers that match late");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : 2;
  }
  auto ca = core::ModelSigner::Load(team_dir + "/ca.pem", team_dir + "/ca.key");
  if (!ca.ok()) return std::fprintf(stderr, "rmx-revoke: %s\n", ca.status().ToString().c_str()), 2;
  core::RevocationList list;
  list.serial = serial;
  list.issued_ms = int64_t(std::chrono::duration_cast<std::chrono::milliseconds>(
                               std::chrono::system_clock::now().time_since_epoch()).count());
  list.revoked.insert(revoked.begin(), revoked.end());
  auto sig = core::SignRevocationList(**ca, list);
  if (!sig.ok()) return std::fprintf(stderr, "rmx-revoke: %s\n", sig.status().ToString().c_str()), 1;
  tools::AnnounceWaiter waiter(wait_for);
  auto bus = net::Bus::Open({"rmx-revoke", domain, dds_config, 2000}, &waiter);
  if (!bus.ok()) return std::fprintf(stderr, "rmx-revoke: %s\n", bus.status().ToString().c_str()), 1;
  if (!wait_for.empty() && !waiter.WaitSeen(timeout_ms))
    return std::fprintf(stderr, "rmx-revoke: robot %s not seen within %d ms\n", wait_for.c_str(), timeout_ms), 1;
  if (!wait_for.empty()) {
    if (Status s = (*bus)->WaitForReaders(net::Bus::Outbound::kRevocations, 1, timeout_ms, wait_for); !s.ok())
      return std::fprintf(stderr, "rmx-revoke: %s\n", s.ToString().c_str()), 1;
  }
  net::RevocationMsg m{(*ca)->subject(), list.serial, core::EncodeRevocationList(list), *sig};
  if (Status s = (*bus)->PublishRevocation(m); !s.ok())
    return std::fprintf(stderr, "rmx-revoke: %s\n", s.ToString().c_str()), 1;
  if (Status s = (*bus)->FlushRevocations(timeout_ms); !s.ok())
    return std::fprintf(stderr, "rmx-revoke: %s\n", s.ToString().c_str()), 1;
  std::this_thread::sleep_for(std::chrono::milliseconds(linger_ms));
  std::printf("published revocation list %llu revoking %zu robot(s)\n", (unsigned long long)list.serial, list.revoked.size());
  return 0;
}
