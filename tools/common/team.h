// Driving a team of real rmxd processes from a tool (reproductions, benchmarks): start daemons with
// generated configs, call their verbs over DDS (net::Client, the same requests rmxctl sends), feed and
// evaluate datasets, kill and restart them. Every daemon started is SIGKILLed, by PID, when the Team
// is destroyed. Not thread-safe.
#pragma once

#include <sys/types.h>

#include <chrono>
#include <functional>
#include <map>
#include <memory>
#include <string>

#include "core/cbor.h"
#include "core/dataset.h"
#include "core/status.h"

namespace rmx::net {
class Client;
}

namespace rmx::tools {

using core::Json;

// The directory holding the running executable (where rmxd and rmxctl are built).
std::string BinDir();

class Team {
 public:
  // `workdir` (created if missing) receives configs, stores and logs. `domain` must be unused by
  // other processes on this host. kIo when DDS cannot be joined.
  static Result<std::unique_ptr<Team>> Create(int domain, const std::string& workdir);
  ~Team();
  Team(const Team&) = delete;
  Team& operator=(const Team&) = delete;

  int domain() const { return domain_; }
  const std::string& workdir() const { return workdir_; }

  // Writes `config` (its robot_id, domain and store are filled in when missing) and starts rmxd;
  // returns once the daemon answers, or kTimeout with the tail of its log.
  Status Start(Json config, std::chrono::milliseconds timeout = std::chrono::milliseconds(15000));
  // Like Start, but returns as soon as the process runs (for starting many daemons at once).
  Status Spawn(Json config);
  // SIGTERM and wait (clean) or SIGKILL (crash).
  Status Stop(const std::string& robot, bool crash = false);
  Status Restart(const std::string& robot);

  // One verb on one robot; the reply body, or the daemon's error (kFailedPrecondition "robot: msg").
  Result<Json> Call(const std::string& robot, const std::string& verb, const Json& args = Json::object(),
                    std::chrono::milliseconds timeout = std::chrono::milliseconds(60000));
  Result<Json> Ingest(const std::string& robot, const std::string& learner, const core::Dataset& rows);
  Result<Json> Eval(const std::string& robot, const std::string& learner, const core::Dataset& rows);

  // Calls `pred` every 50 ms until true (Ok) or `timeout` (kTimeout naming `what`).
  Status WaitUntil(const std::function<bool()>& pred, std::chrono::milliseconds timeout, const std::string& what);
  // The latest model of (owner, learner) as `robot` stores it, or null.
  Json Model(const std::string& robot, const std::string& owner, const std::string& learner);

  std::string Log(const std::string& robot) const;
  // The daemon's process id, or -1 when it is not running (for memory and CPU figures).
  pid_t Pid(const std::string& robot) const;

 private:
  Team(int domain, std::string workdir, std::unique_ptr<net::Client> client);
  struct Member {
    Json config;
    std::string config_path, log_path;
    pid_t pid = -1;
  };
  int domain_;
  std::string workdir_;
  std::unique_ptr<net::Client> client_;
  std::map<std::string, Member> members_;
};

// Dataset <-> the daemon's dataset argument ({"features", "x", "labels", "context_ids"}).
Json DatasetArgs(const core::Dataset& d);

}  // namespace rmx::tools
