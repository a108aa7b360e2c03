// The daemon's side of rmxctl's request/reply over rmx/Command: a table of verbs, each run on the
// control executor (cheap reads) or the learn executor (anything that touches a learner), and a cache
// of replies by request id, so that a resent request is answered again, not run again. A handler
// returns the reply body, or a Status whose code becomes the reply code (kInvalidArgument, kNotFound
// -> 2 usage; others -> 1). Handle() runs on the control executor; replies may be sent from either.
#pragma once

#include <deque>
#include <functional>
#include <map>
#include <optional>
#include <string>

#include "core/thread_annotations.h"
#include "core/model.h"
#include "executor.h"
#include "net/messages.h"
#include "stats.h"

namespace rmx::daemon {

class CommandServer {
 public:
  using Reply = Result<core::Bytes>;
  using Handler = std::function<Reply(const core::Bytes& args)>;
  using Respond = std::function<void(const Reply& reply)>;
  // Answers later, through `respond` (once, from any thread): for verbs that wait on a peer.
  using AsyncHandler = std::function<void(const core::Bytes& args, Respond respond)>;
  using Send = std::function<Status(const net::ReplyMsg& reply)>;
  enum class Thread { kControl, kLearn };
  static constexpr size_t kReplyCache = 256;  // requests remembered

  // `learn` runs the kLearn verbs; `send` publishes a reply (the bus in rmxd).
  CommandServer(std::string robot_id, Executor* learn, Stats* stats, Send send);
  CommandServer(const CommandServer&) = delete;
  CommandServer& operator=(const CommandServer&) = delete;

  // limits.command_bytes (before the first Handle): a request whose body is larger is answered with an
  // error and counted (commands_dropped/too_large) before its body is decoded. Default: no limit.
  void SetMaxBodyBytes(uint64_t bytes) { max_body_bytes_ = bytes; }

  // Register a verb (before the first Handle); a name registered twice keeps the last handler.
  void Add(const std::string& verb, Thread thread, Handler handler);
  void AddAsync(const std::string& verb, AsyncHandler handler);

  // A request addressed to this robot (control executor).
  void Handle(const net::CommandMsg& cmd);

 private:
  struct Verb {
    Thread thread = Thread::kControl;
    Handler handler;
    AsyncHandler async;
  };
  void Answer(const net::CommandMsg& cmd, const Reply& reply);

  const std::string robot_id_;
  Executor* learn_;
  Stats* stats_;
  Send send_;
  std::map<std::string, Verb> verbs_;  // written before the first Handle, then read-only
  uint64_t max_body_bytes_ = UINT64_MAX;  // likewise
  core::Mutex replies_mu_;              // guards replies_ and reply_order_ (answers come from both executors)
  std::map<std::string, std::optional<net::ReplyMsg>> replies_ RMX_GUARDED_BY(replies_mu_);  // nullopt = still running
  std::deque<std::string> reply_order_ RMX_GUARDED_BY(replies_mu_);
};

}  // namespace rmx::daemon
