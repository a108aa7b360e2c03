#include "common/announce_waiter.h"

#include <chrono>

namespace rmx::tools {

bool AnnounceWaiter::WaitSeen(int timeout_ms) {
  std::unique_lock<std::mutex> lock(mu_);
  return cv_.wait_for(lock, std::chrono::milliseconds(timeout_ms), [&] { return seen_; });
}

void AnnounceWaiter::OnAnnounce(net::AnnounceMsg&& m) {
  if (!target_.empty() && m.robot_id != target_) return;
  std::lock_guard<std::mutex> lock(mu_);
  seen_ = true;
  cv_.notify_all();
}

}  // namespace rmx::tools
