#include "commit_queue.h"

#include <gtest/gtest.h>

#include <chrono>
#include <future>
#include <mutex>
#include <thread>

namespace rmx::daemon {
namespace {

using namespace std::chrono_literals;
using Commits = std::vector<std::vector<int>>;

// Runs `fn` on the executor and waits for it.
void On(Executor& e, const std::function<void()>& fn) {
  std::promise<void> done;
  ASSERT_TRUE(e.Post([&] {
    fn();
    done.set_value();
  }));
  ASSERT_EQ(done.get_future().wait_for(5s), std::future_status::ready);
}

// Holds the executor until the returned promise is set, so that what is posted meanwhile queues up.
std::promise<void> Hold(Executor& e) {
  std::promise<void> gate;
  auto opened = gate.get_future().share();
  e.Post([opened] { opened.wait(); });
  return gate;
}

TEST(CommitQueue, WhatIsQueuedBeforeTheCommitTaskRunsGoesInOneCommit) {
  Executor e("test");
  Commits commits;  // touched on the executor only
  CommitQueue<int> q(&e, 100, [&](std::vector<int>&& r) { commits.push_back(r); });
  // Three checks queued back to back: the first posts the commit, which runs after the third.
  auto gate = Hold(e);
  for (int i = 1; i <= 3; i++) ASSERT_TRUE(e.Post([&q, i] { q.Add(int(i)); }));
  gate.set_value();
  On(e, [] {});
  On(e, [&] { q.Add(4); });  // alone: its own commit, after the task above
  On(e, [] {});
  On(e, [&] { EXPECT_EQ(commits, (Commits{{1, 2, 3}, {4}})); });
}

TEST(CommitQueue, AFullQueueCommitsAtOnceAndTheLaterTaskFindsNothing) {
  Executor e("test");
  Commits commits;
  CommitQueue<int> q(&e, 3, [&](std::vector<int>&& r) { commits.push_back(r); });
  auto gate = Hold(e);
  for (int i = 1; i <= 7; i++) ASSERT_TRUE(e.Post([&q, i] { q.Add(int(i)); }));
  gate.set_value();
  On(e, [] {});
  On(e, [&] {
    EXPECT_EQ(commits, (Commits{{1, 2, 3}, {4, 5, 6}, {7}}));
    EXPECT_EQ(q.Waiting(), 0u);
  });
}

TEST(CommitQueue, OnceTheExecutorStopsAnAddCommitsAtOnce) {
  Commits commits;
  std::mutex mu;
  {
    Executor e("test");
    CommitQueue<int> q(&e, 100, [&](std::vector<int>&& r) {
      std::lock_guard<std::mutex> lock(mu);
      commits.push_back(r);
    });
    // Queued behind the stop: they run while the executor drains and takes no new task.
    ASSERT_TRUE(e.Post([] { std::this_thread::sleep_for(50ms); }));
    ASSERT_TRUE(e.Post([&q] { q.Add(1); }));
    ASSERT_TRUE(e.Post([&q] { q.Add(2); }));
    e.Stop();
  }
  std::lock_guard<std::mutex> lock(mu);
  EXPECT_EQ(commits, (Commits{{1}, {2}}));
}

}  // namespace
}  // namespace rmx::daemon
