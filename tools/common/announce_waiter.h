// For the test tools that join a domain as a fake robot or as the team CA (rmx-inject, rmx-revoke):
// a bus handler that lets them publish only once a given robot has announced itself. Every other
// sample kind is ignored (BusHandler's no-op defaults); a tool that also serves chunk requests
// overrides OnChunkRequest.
#pragma once

#include <condition_variable>
#include <mutex>
#include <string>

#include "net/bus.h"

namespace rmx::tools {

class AnnounceWaiter : public net::BusHandler {
 public:
  // `robot_id` empty: the first announce from any robot counts.
  explicit AnnounceWaiter(std::string robot_id) : target_(std::move(robot_id)) {}
  // True once the robot's announce has arrived, false after `timeout_ms` without it.
  bool WaitSeen(int timeout_ms);
  void OnAnnounce(net::AnnounceMsg&& m) override;

 private:
  const std::string target_;
  std::mutex mu_;
  std::condition_variable cv_;
  bool seen_ = false;
};

}  // namespace rmx::tools
