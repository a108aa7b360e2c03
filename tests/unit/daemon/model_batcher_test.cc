#include "model_batcher.h"

#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <future>
#include <mutex>
#include <thread>

namespace rmx::daemon {
namespace {

using namespace std::chrono_literals;

core::WireModel Model(const std::string& learner, uint64_t version, size_t bytes = 10) {
  core::WireModel w;
  w.owner = "robot-b";
  w.learner = learner;
  w.version = version;
  w.payload.assign(bytes, uint8_t(version));
  return w;
}

// Collects what the batcher hands over, batch by batch.
struct Sink {
  std::mutex mu;
  std::condition_variable cv;
  std::vector<std::vector<std::pair<std::string, uint64_t>>> batches;
  size_t models = 0;

  ModelBatcher::Process Fn() {
    return [this](std::vector<core::WireModel>&& batch) {
      std::lock_guard<std::mutex> lock(mu);
      batches.emplace_back();
      for (const auto& w : batch) batches.back().emplace_back(w.learner, w.version);
      models += batch.size();
      cv.notify_all();
    };
  }
  bool WaitFor(size_t n) {
    std::unique_lock<std::mutex> lock(mu);
    return cv.wait_for(lock, 5s, [&] { return models >= n; });
  }
  std::vector<size_t> Sizes() {
    std::lock_guard<std::mutex> lock(mu);
    std::vector<size_t> out;
    for (const auto& b : batches) out.push_back(b.size());
    return out;
  }
  std::vector<uint64_t> Versions() {
    std::lock_guard<std::mutex> lock(mu);
    std::vector<uint64_t> out;
    for (const auto& b : batches)
      for (const auto& m : b) out.push_back(m.second);
    return out;
  }
};

// Holds the executor busy until Release(), so pushes queue up behind it.
struct Gate {
  std::promise<void> open;
  std::shared_future<void> opened = open.get_future().share();
  void Block(Executor& e) {
    auto f = opened;
    e.Post([f] { f.wait(); });
  }
  void Release() { open.set_value(); }
};

TEST(ModelBatcher, ALoneModelIsHandedOverWithoutWaitingForMore) {
  Sink sink;
  Executor e("test");
  ModelBatcher b(&e, sink.Fn(), 64, 1 << 20);
  ASSERT_TRUE(b.Push(Model("x", 1)));
  ASSERT_TRUE(sink.WaitFor(1));
  EXPECT_EQ(sink.Sizes(), std::vector<size_t>({1}));
  EXPECT_EQ(b.Queued(), 0u);
}

TEST(ModelBatcher, WhatQueuedUpGoesInBatchesOfAtMostMaxModelsInArrivalOrder) {
  Sink sink;
  Executor e("test");
  ModelBatcher b(&e, sink.Fn(), 4, 1 << 20);
  Gate gate;
  gate.Block(e);
  for (uint64_t v = 1; v <= 10; v++) ASSERT_TRUE(b.Push(Model("x", v)));
  EXPECT_EQ(b.Queued(), 10u);
  gate.Release();
  ASSERT_TRUE(sink.WaitFor(10));
  EXPECT_EQ(sink.Sizes(), std::vector<size_t>({4, 4, 2}));
  EXPECT_EQ(sink.Versions(), std::vector<uint64_t>({1, 2, 3, 4, 5, 6, 7, 8, 9, 10}));
}

TEST(ModelBatcher, ABatchStaysWithinMaxBytesAndALargerModelGoesAlone) {
  Sink sink;
  Executor e("test");
  ModelBatcher b(&e, sink.Fn(), 64, 250);
  Gate gate;
  gate.Block(e);
  ASSERT_TRUE(b.Push(Model("x", 1, 100)));
  ASSERT_TRUE(b.Push(Model("x", 2, 100)));
  ASSERT_TRUE(b.Push(Model("x", 3, 100)));
  ASSERT_TRUE(b.Push(Model("x", 4, 1000)));  // over the limit on its own
  ASSERT_TRUE(b.Push(Model("x", 5, 100)));
  gate.Release();
  ASSERT_TRUE(sink.WaitFor(5));
  EXPECT_EQ(sink.Sizes(), std::vector<size_t>({2, 1, 1, 1}));
  EXPECT_EQ(sink.Versions(), std::vector<uint64_t>({1, 2, 3, 4, 5}));
}

TEST(ModelBatcher, StoppingTheExecutorHandsOverEverythingQueuedThenRefuses) {
  Sink sink;
  Executor e("test");
  ModelBatcher b(&e, sink.Fn(), 3, 1 << 20);
  Gate gate;
  gate.Block(e);
  for (uint64_t v = 1; v <= 10; v++) ASSERT_TRUE(b.Push(Model("x", v)));
  // Stop() while the drain is still queued: the executor then takes no new task, so the follow-up
  // drains cannot be posted and the last one must hand over the rest itself.
  std::thread stopper([&] { e.Stop(); });
  while (e.Post([] {})) std::this_thread::sleep_for(1ms);  // until Stop() has begun
  // A drain is still pending, so these are accepted, and must be handed over as well.
  ASSERT_TRUE(b.Push(Model("x", 11)));
  ASSERT_TRUE(b.Push(Model("x", 12)));
  gate.Release();
  stopper.join();
  EXPECT_EQ(sink.Versions(), std::vector<uint64_t>({1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12}));
  EXPECT_EQ(b.Queued(), 0u) << "a model accepted by Push was not handed over";
  for (size_t s : sink.Sizes()) EXPECT_LE(s, 3u);
  EXPECT_FALSE(b.Push(Model("x", 13)));  // nothing pending, executor stopped
  EXPECT_EQ(b.Queued(), 0u);
}

TEST(ModelBatcher, ConcurrentPushersLoseNothingAndKeepEachOnesOrder) {
  Sink sink;
  Executor e("test");
  ModelBatcher b(&e, sink.Fn(), 8, 1 << 20);
  constexpr int kThreads = 4, kEach = 300;
  std::vector<std::thread> pushers;
  for (int t = 0; t < kThreads; t++)
    pushers.emplace_back([&, t] {
      for (uint64_t v = 1; v <= kEach; v++) ASSERT_TRUE(b.Push(Model("t" + std::to_string(t), v)));
    });
  for (auto& p : pushers) p.join();
  ASSERT_TRUE(sink.WaitFor(kThreads * kEach));
  std::lock_guard<std::mutex> lock(sink.mu);
  std::map<std::string, uint64_t> last;
  size_t total = 0;
  for (const auto& batch : sink.batches) {
    EXPECT_LE(batch.size(), 8u);
    for (const auto& [learner, v] : batch) {
      EXPECT_EQ(v, last[learner] + 1) << learner;
      last[learner] = v;
      total++;
    }
  }
  EXPECT_EQ(total, size_t(kThreads * kEach));
}

}  // namespace
}  // namespace rmx::daemon
