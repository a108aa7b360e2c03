#include "command_server.h"

#include <spdlog/spdlog.h>

namespace rmx::daemon {

CommandServer::CommandServer(std::string robot_id, Executor* learn, Stats* stats, Send send)
    : robot_id_(std::move(robot_id)), learn_(learn), stats_(stats), send_(std::move(send)) {}

void CommandServer::Add(const std::string& verb, Thread thread, Handler handler) {
  verbs_[verb] = Verb{thread, std::move(handler), nullptr};
}

void CommandServer::AddAsync(const std::string& verb, AsyncHandler handler) {
  verbs_[verb] = Verb{Thread::kControl, nullptr, std::move(handler)};
}

void CommandServer::Handle(const net::CommandMsg& cmd) {
  {
    core::MutexLock lock(replies_mu_);
    auto it = replies_.find(cmd.request_id);
    if (it != replies_.end()) {
      // A resend: answer again if done, else let the running one answer.
      if (it->second) (void)send_(*it->second);
      return;
    }
    replies_[cmd.request_id] = std::nullopt;
    reply_order_.push_back(cmd.request_id);
    while (reply_order_.size() > kReplyCache) {
      replies_.erase(reply_order_.front());
      reply_order_.pop_front();
    }
  }
  stats_->Inc("commands");
  if (cmd.body.size() > max_body_bytes_) {
    stats_->Inc("commands_dropped/too_large");
    spdlog::warn("dropped command '{}' from {}: {} bytes, more than limits.command_bytes ({})", cmd.verb,
                 cmd.client_id, cmd.body.size(), max_body_bytes_);
    return Answer(cmd, Status::InvalidArgument("command of " + std::to_string(cmd.body.size()) +
                                               " bytes, more than this robot's limits.command_bytes (" +
                                               std::to_string(max_body_bytes_) + ")"));
  }
  auto it = verbs_.find(cmd.verb);
  if (it == verbs_.end()) return Answer(cmd, Status::InvalidArgument("unknown verb '" + cmd.verb + "'"));
  const Verb& v = it->second;
  if (v.async) return v.async(cmd.body, [this, cmd](const Reply& r) { Answer(cmd, r); });
  if (v.thread == Thread::kControl) return Answer(cmd, v.handler(cmd.body));
  if (!learn_->Post([this, cmd, h = v.handler] { Answer(cmd, h(cmd.body)); }))
    Answer(cmd, Status::FailedPrecondition("daemon is shutting down"));
}

void CommandServer::Answer(const net::CommandMsg& cmd, const Reply& reply) {
  net::ReplyMsg r;
  r.request_id = cmd.request_id;
  r.robot_id = robot_id_;
  r.client_id = cmd.client_id;
  if (reply.ok()) {
    r.body = *reply;
  } else {
    const Code c = reply.status().code();
    r.code = (c == Code::kInvalidArgument || c == Code::kNotFound) ? 2 : 1;
    r.error = reply.status().message();
  }
  {
    core::MutexLock lock(replies_mu_);
    if (auto it = replies_.find(cmd.request_id); it != replies_.end()) it->second = r;
  }
  if (Status s = send_(r); !s.ok()) spdlog::warn("reply to {}: {}", cmd.client_id, s.ToString());
}

}  // namespace rmx::daemon
