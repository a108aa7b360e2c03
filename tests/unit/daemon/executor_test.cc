// The serial executor: tasks run in order on one thread; a held executor runs nothing until
// Release(); Stop() finishes a running executor's queue and drops a still-held one's.
#include "executor.h"

#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <future>
#include <thread>
#include <vector>

namespace rmx::daemon {
namespace {

TEST(Executor, RunsTasksInTheOrderPostedOnOneThread) {
  std::vector<int> order;
  std::thread::id first;
  bool one_thread = true;
  {
    Executor e("test");
    for (int i = 0; i < 100; i++)
      e.Post([&, i] {
        if (i == 0) first = std::this_thread::get_id();
        one_thread &= std::this_thread::get_id() == first;
        order.push_back(i);
      });
  }  // the destructor finishes the queue
  ASSERT_EQ(order.size(), 100u);
  for (int i = 0; i < 100; i++) EXPECT_EQ(order[size_t(i)], i);
  EXPECT_TRUE(one_thread);
  EXPECT_NE(first, std::this_thread::get_id());
}

TEST(Executor, AHeldExecutorRunsNothingUntilReleasedThenAllInOrder) {
  Executor e("held", Executor::Mode::kHeld);
  std::atomic<int> ran{0};
  std::vector<int> order;
  for (int i = 0; i < 5; i++) e.Post([&, i] { order.push_back(i); ran++; });
  std::this_thread::sleep_for(std::chrono::milliseconds(50));
  EXPECT_EQ(ran.load(), 0);
  EXPECT_EQ(e.Pending(), 5u);
  std::promise<void> done;
  e.Post([&] { done.set_value(); });
  e.Release();
  ASSERT_EQ(done.get_future().wait_for(std::chrono::seconds(10)), std::future_status::ready);
  EXPECT_EQ(ran.load(), 5);
  EXPECT_EQ(order, (std::vector<int>{0, 1, 2, 3, 4}));
  e.Release();  // idempotent
}

TEST(Executor, StopDropsAStillHeldQueueAndRefusesNewTasks) {
  std::atomic<int> ran{0};
  Executor e("held", Executor::Mode::kHeld);
  e.Post([&] { ran++; });
  e.Stop();
  EXPECT_EQ(ran.load(), 0);
  EXPECT_FALSE(e.Post([&] { ran++; }));
  e.Stop();  // idempotent
  EXPECT_EQ(ran.load(), 0);
}

TEST(Executor, StopFinishesWhatARunningExecutorHasQueued) {
  std::atomic<int> ran{0};
  Executor e("test");
  for (int i = 0; i < 20; i++)
    e.Post([&] {
      std::this_thread::sleep_for(std::chrono::milliseconds(1));
      ran++;
    });
  e.Stop();
  EXPECT_EQ(ran.load(), 20);
}

TEST(Executor, ATaskThatThrowsDoesNotStopTheOthers) {
  std::atomic<int> ran{0};
  {
    Executor e("test");
    e.Post([] { throw std::runtime_error("boom"); });
    e.Post([&] { ran++; });
  }
  EXPECT_EQ(ran.load(), 1);
}

}  // namespace
}  // namespace rmx::daemon
