// net::MatchedRobots on more matched endpoints than its first guess of 64 (Cyclone then returns the
// count, larger than the array). One participant on the built-in loopback config, domain 201 as in
// bus_test.cc; the readers' tag is unique to this process, so other tests' endpoints do not count.
#include "net/matched.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <thread>
#include <vector>

#include "net/endpoint.h"
#include "net/participant.h"

namespace rmx::net {
namespace {

TEST(MatchedRobots, ListsEveryMatchedReaderBeyondItsFirstArray) {
  unsetenv("CYCLONEDDS_URI");
  Result<Participant> pp = Participant::Open({201, "", "matched-test"});
  ASSERT_TRUE(pp.ok()) << pp.status().ToString();
  Result<Writer<RevocationMsg>> w = Writer<RevocationMsg>::Create(pp->get(), MappingQos());
  ASSERT_TRUE(w.ok()) << w.status().ToString();
  const std::string tag = "matched-" + std::to_string(getpid());
  constexpr int kReaders = 150;
  std::vector<Reader<RevocationMsg>> readers;
  for (int i = 0; i < kReaders; i++) {
    Result<Reader<RevocationMsg>> r = Reader<RevocationMsg>::Create(pp->get(), Tagged(MappingQos(), tag));
    ASSERT_TRUE(r.ok()) << r.status().ToString();
    readers.push_back(std::move(r).value());
  }
  long tagged = 0;
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(5);
  do {
    const std::vector<std::string> m = MatchedRobots(w->get(), true);
    tagged = std::count(m.begin(), m.end(), tag);
    if (tagged == kReaders) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  } while (std::chrono::steady_clock::now() < deadline);
  EXPECT_EQ(tagged, kReaders);
  EXPECT_TRUE(HasRobot(MatchedRobots(w->get(), true), tag));
  EXPECT_FALSE(HasRobot(MatchedRobots(w->get(), true), tag + "-other"));
}

}  // namespace
}  // namespace rmx::net
