#include "common/team.h"

#include <signal.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <fcntl.h>
#include <unistd.h>

#include <climits>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <thread>

#include "net/client.h"

namespace rmx::tools {
namespace {

using Clock = std::chrono::steady_clock;

int WaitPid(pid_t pid, std::chrono::milliseconds timeout) {
  const auto deadline = Clock::now() + timeout;
  for (;;) {
    int st = 0;
    if (waitpid(pid, &st, WNOHANG) == pid) return WIFEXITED(st) ? WEXITSTATUS(st) : 128 + WTERMSIG(st);
    if (Clock::now() >= deadline) return -1;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
}

}  // namespace

std::string BinDir() {
  char buf[PATH_MAX];
  ssize_t n = readlink("/proc/self/exe", buf, sizeof buf - 1);
  if (n <= 0) return ".";
  buf[n] = 0;
  return std::filesystem::path(buf).parent_path().string();
}

Json DatasetArgs(const core::Dataset& d) {
  Json a = {{"features", d.features}, {"x", core::BinaryMatrix(d.x)}, {"labels", d.labels}};
  if (!d.context_ids.empty()) a["context_ids"] = d.context_ids;
  return a;
}

Result<std::unique_ptr<Team>> Team::Create(int domain, const std::string& workdir) {
  std::error_code ec;
  std::filesystem::create_directories(workdir, ec);
  if (ec) return Status::Io("cannot create " + workdir + ": " + ec.message());
  unsetenv("CYCLONEDDS_URI");  // daemons and this client use the built-in loopback config
  RMX_ASSIGN_OR_RETURN(std::unique_ptr<net::Client> client, net::Client::Open({domain, ""}));
  return std::unique_ptr<Team>(new Team(domain, workdir, std::move(client)));
}

Team::Team(int domain, std::string workdir, std::unique_ptr<net::Client> client)
    : domain_(domain), workdir_(std::move(workdir)), client_(std::move(client)) {}

Team::~Team() {
  for (auto& [id, m] : members_)
    if (m.pid > 0) {
      kill(m.pid, SIGKILL);
      WaitPid(m.pid, std::chrono::milliseconds(5000));
    }
}

Status Team::Start(Json config, std::chrono::milliseconds timeout) {
  const std::string id = config.value("robot_id", "");
  RMX_RETURN_IF_ERROR(Spawn(std::move(config)));
  Status up = WaitUntil([&] { return Call(id, "stats", Json::object(), std::chrono::milliseconds(1000)).ok(); },
                        timeout, "rmxd " + id + " to answer");
  if (!up.ok()) return Status::Timeout(up.message() + "; log:\n" + Log(id));
  return Status::Ok();
}

Status Team::Spawn(Json config) {
  if (!config.contains("robot_id")) return Status::InvalidArgument("config has no robot_id");
  const std::string id = config["robot_id"].get<std::string>();
  config["domain"] = domain_;
  if (!config.contains("store")) config["store"] = workdir_ + "/" + id + ".db";
  Member& m = members_[id];
  if (m.pid > 0) return Status::AlreadyExists("robot " + id + " is running");
  m.config = config;
  m.config_path = workdir_ + "/" + id + ".json";
  m.log_path = workdir_ + "/" + id + ".log";
  std::ofstream(m.config_path) << config.dump(2);
  const std::string rmxd = BinDir() + "/rmxd";
  pid_t pid = fork();
  if (pid == 0) {
    int fd = open(m.log_path.c_str(), O_WRONLY | O_CREAT | O_APPEND, 0644);
    dup2(fd, 1);
    dup2(fd, 2);
    execl(rmxd.c_str(), rmxd.c_str(), "--config", m.config_path.c_str(), static_cast<char*>(nullptr));
    _exit(127);
  }
  if (pid < 0) return Status::Io("fork failed");
  m.pid = pid;
  return Status::Ok();
}

Status Team::Stop(const std::string& robot, bool crash) {
  auto it = members_.find(robot);
  if (it == members_.end() || it->second.pid <= 0) return Status::NotFound("robot " + robot + " is not running");
  kill(it->second.pid, crash ? SIGKILL : SIGTERM);
  const int rc = WaitPid(it->second.pid, std::chrono::milliseconds(15000));
  if (rc < 0) kill(it->second.pid, SIGKILL), WaitPid(it->second.pid, std::chrono::milliseconds(5000));
  it->second.pid = -1;
  if (!crash && rc != 0) return Status::Internal("rmxd " + robot + " exited with " + std::to_string(rc));
  return Status::Ok();
}

Status Team::Restart(const std::string& robot) {
  auto it = members_.find(robot);
  if (it == members_.end()) return Status::NotFound("robot " + robot + " was never started");
  if (it->second.pid > 0) RMX_RETURN_IF_ERROR(Stop(robot));
  return Start(it->second.config);
}

Result<Json> Team::Call(const std::string& robot, const std::string& verb, const Json& args,
                        std::chrono::milliseconds timeout) {
  RMX_ASSIGN_OR_RETURN(net::ReplyMsg reply, client_->Call(robot, verb, core::ToCbor(args), timeout));
  if (reply.code != 0) return Status::FailedPrecondition(robot + ": " + reply.error);
  return core::FromCbor(reply.body);
}

Result<Json> Team::Ingest(const std::string& robot, const std::string& learner, const core::Dataset& rows) {
  Json a = DatasetArgs(rows);
  a["learner"] = learner;
  return Call(robot, "ingest", a);
}

Result<Json> Team::Eval(const std::string& robot, const std::string& learner, const core::Dataset& rows) {
  Json a = DatasetArgs(rows);
  a["learner"] = learner;
  return Call(robot, "eval", a);
}

Status Team::WaitUntil(const std::function<bool()>& pred, std::chrono::milliseconds timeout, const std::string& what) {
  const auto deadline = Clock::now() + timeout;
  for (;;) {
    if (pred()) return Status::Ok();
    if (Clock::now() >= deadline) return Status::Timeout("timed out waiting for " + what);
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
}

Json Team::Model(const std::string& robot, const std::string& owner, const std::string& learner) {
  auto r = Call(robot, "models", {{"peer", owner}}, std::chrono::milliseconds(5000));
  if (!r.ok()) return nullptr;
  for (const auto& m : (*r)["models"])
    if (m["learner"] == learner) return m;
  return nullptr;
}

std::string Team::Log(const std::string& robot) const {
  auto it = members_.find(robot);
  if (it == members_.end()) return "";
  std::ifstream in(it->second.log_path);
  std::ostringstream os;
  os << in.rdbuf();
  std::string s = os.str();
  return s.size() > 4000 ? s.substr(s.size() - 4000) : s;
}

pid_t Team::Pid(const std::string& robot) const {
  auto it = members_.find(robot);
  return it == members_.end() ? -1 : it->second.pid;
}

}  // namespace rmx::tools
