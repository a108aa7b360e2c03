// CommandServer: the verb table, the thread each verb runs on, reply codes, and the reply cache.
#include "command_server.h"

#include <gtest/gtest.h>

#include <atomic>
#include <condition_variable>
#include <thread>

#include "core/cbor.h"

namespace rmx::daemon {
namespace {

using namespace std::chrono_literals;

struct Sent {
  std::mutex mu;
  std::condition_variable cv;
  std::vector<net::ReplyMsg> replies;
  CommandServer::Send Fn() {
    return [this](const net::ReplyMsg& r) {
      std::lock_guard<std::mutex> lock(mu);
      replies.push_back(r);
      cv.notify_all();
      return Status::Ok();
    };
  }
  bool WaitFor(size_t n) {
    std::unique_lock<std::mutex> lock(mu);
    return cv.wait_for(lock, 5s, [&] { return replies.size() >= n; });
  }
};

net::CommandMsg Cmd(const std::string& id, const std::string& verb) { return {id, "client", "me", verb, {}}; }

TEST(CommandServerTest, RunsEachVerbOnItsThreadAndAnswersTheClient) {
  Executor learn("learn");
  Stats stats;
  Sent sent;
  CommandServer server("me", &learn, &stats, sent.Fn());
  std::thread::id control_thread = std::this_thread::get_id(), ran_on;
  server.Add("here", CommandServer::Thread::kControl, [&](const core::Bytes&) {
    ran_on = std::this_thread::get_id();
    return core::ToCbor({{"ok", 1}});
  });
  std::atomic<bool> on_learn{false};
  server.Add("there", CommandServer::Thread::kLearn, [&](const core::Bytes&) {
    on_learn = std::this_thread::get_id() != control_thread;
    return core::Bytes{};
  });
  server.Handle(Cmd("1", "here"));
  EXPECT_EQ(ran_on, control_thread);
  server.Handle(Cmd("2", "there"));
  ASSERT_TRUE(sent.WaitFor(2));
  EXPECT_TRUE(on_learn);
  std::lock_guard<std::mutex> lock(sent.mu);
  EXPECT_EQ(sent.replies[0].request_id, "1");
  EXPECT_EQ(sent.replies[0].robot_id, "me");
  EXPECT_EQ(sent.replies[0].client_id, "client");
  EXPECT_EQ(sent.replies[0].code, 0);
  EXPECT_EQ((*core::FromCbor(sent.replies[0].body))["ok"], 1);
  EXPECT_EQ(stats.Get("commands"), 2u);
}

TEST(CommandServerTest, ErrorsBecomeReplyCodesUsageForBadArgumentsAndUnknownThings) {
  Executor learn("learn");
  Stats stats;
  Sent sent;
  CommandServer server("me", &learn, &stats, sent.Fn());
  server.Add("bad", CommandServer::Thread::kControl, [](const core::Bytes&) { return Status::InvalidArgument("no"); });
  server.Add("missing", CommandServer::Thread::kControl, [](const core::Bytes&) { return Status::NotFound("x"); });
  server.Add("broken", CommandServer::Thread::kControl, [](const core::Bytes&) { return Status::Io("disk"); });
  for (const char* v : {"bad", "missing", "broken", "nonsense"}) server.Handle(Cmd(v, v));
  ASSERT_TRUE(sent.WaitFor(4));
  std::lock_guard<std::mutex> lock(sent.mu);
  EXPECT_EQ(sent.replies[0].code, 2);
  EXPECT_EQ(sent.replies[1].code, 2);
  EXPECT_EQ(sent.replies[2].code, 1);
  EXPECT_EQ(sent.replies[2].error, "disk");
  EXPECT_EQ(sent.replies[3].code, 2);
  EXPECT_EQ(sent.replies[3].error, "unknown verb 'nonsense'");
}

// Issue 22: limits.command_bytes. A body over the limit never reaches its verb; one at it does.
TEST(CommandServerTest, ACommandOverTheSizeLimitIsAnsweredWithAnErrorAndCountedWithoutRunning) {
  Executor learn("learn");
  Stats stats;
  Sent sent;
  CommandServer server("me", &learn, &stats, sent.Fn());
  server.SetMaxBodyBytes(100);
  int ran = 0;
  server.Add("v", CommandServer::Thread::kControl, [&](const core::Bytes&) { return ran++, core::Bytes{}; });
  net::CommandMsg big = Cmd("1", "v"), limit = Cmd("2", "v");
  big.body.assign(101, 0);
  limit.body.assign(100, 0);
  server.Handle(big);
  server.Handle(limit);
  ASSERT_TRUE(sent.WaitFor(2));
  EXPECT_EQ(ran, 1);
  std::lock_guard<std::mutex> lock(sent.mu);
  EXPECT_EQ(sent.replies[0].code, 2);
  EXPECT_EQ(sent.replies[0].error, "command of 101 bytes, more than this robot's limits.command_bytes (100)");
  EXPECT_EQ(sent.replies[1].code, 0);
  EXPECT_EQ(stats.Get("commands_dropped/too_large"), 1u);
}

TEST(CommandServerTest, AResentRequestIsAnsweredFromTheCacheNotRunAgain) {
  Executor learn("learn");
  Stats stats;
  Sent sent;
  CommandServer server("me", &learn, &stats, sent.Fn());
  int runs = 0;
  server.Add("count", CommandServer::Thread::kControl, [&](const core::Bytes&) {
    runs++;
    return core::ToCbor({{"runs", runs}});
  });
  server.Handle(Cmd("req", "count"));
  server.Handle(Cmd("req", "count"));
  ASSERT_TRUE(sent.WaitFor(2));
  EXPECT_EQ(runs, 1);
  std::lock_guard<std::mutex> lock(sent.mu);
  EXPECT_EQ(sent.replies[1].body, sent.replies[0].body);
}

TEST(CommandServerTest, AResendWhileTheVerbRunsIsLeftToTheRunningOne) {
  Executor learn("learn");
  Stats stats;
  Sent sent;
  CommandServer server("me", &learn, &stats, sent.Fn());
  CommandServer::Respond later;
  server.AddAsync("wait", [&](const core::Bytes&, CommandServer::Respond r) { later = std::move(r); });
  server.Handle(Cmd("w", "wait"));
  server.Handle(Cmd("w", "wait"));  // still running: no second run, no reply yet
  {
    std::lock_guard<std::mutex> lock(sent.mu);
    EXPECT_TRUE(sent.replies.empty());
  }
  later(core::ToCbor({{"done", true}}));
  ASSERT_TRUE(sent.WaitFor(1));
  server.Handle(Cmd("w", "wait"));  // done: answered again from the cache
  ASSERT_TRUE(sent.WaitFor(2));
}

TEST(CommandServerTest, OnlyTheLatestRequestsAreRemembered) {
  Executor learn("learn");
  Stats stats;
  Sent sent;
  CommandServer server("me", &learn, &stats, sent.Fn());
  int runs = 0;
  server.Add("v", CommandServer::Thread::kControl, [&](const core::Bytes&) {
    runs++;
    return core::Bytes{};
  });
  for (size_t i = 0; i <= CommandServer::kReplyCache; i++) server.Handle(Cmd(std::to_string(i), "v"));
  server.Handle(Cmd("0", "v"));  // forgotten: runs again
  server.Handle(Cmd(std::to_string(CommandServer::kReplyCache), "v"));  // remembered
  EXPECT_EQ(runs, int(CommandServer::kReplyCache) + 2);
}

}  // namespace
}  // namespace rmx::daemon
