// daemon::Transfer: a manifest that the bus delivers before the chunk fetcher is attached (a daemon
// restarted while a peer offers a model) is kept and fetched once it is, not dropped.
#include "transfer.h"

#include <gtest/gtest.h>
#include <stdlib.h>

#include <chrono>
#include <filesystem>
#include <thread>

namespace rmx::daemon {
namespace {

constexpr int kDomain = 78;  // unit tests' DDS domains: sync 75-77, net 201

net::ManifestMsg Manifest(const std::string& learner) {
  net::ManifestMsg m;
  m.owner = "robot-a";
  m.learner = learner;
  m.kind = "property";
  m.version = 1;
  m.checksum = "00";
  m.payload_bytes = 300;
  m.digests = {"d1", "d2", "d3"};
  m.sizes = {100, 100, 100};
  return m;
}

class TransferTest : public ::testing::Test {
 protected:
  void SetUp() override {
    std::string tmpl = ::testing::TempDir() + "rmx_transfer_XXXXXX";
    ASSERT_NE(mkdtemp(tmpl.data()), nullptr);
    dir_ = tmpl;
    auto s = store::Store::Open(dir_ + "/b.db");
    ASSERT_TRUE(s.ok()) << s.status().ToString();
    store_ = std::move(s).value();
    config_.robot_id = "robot-b";
    config_.domain = kDomain;
  }
  void TearDown() override {
    transfer_.reset();
    bus_.reset();
    store_.reset();
    std::error_code ec;
    std::filesystem::remove_all(dir_, ec);
  }
  void OpenBus() {
    auto b = net::Bus::Open({"robot-b", kDomain, "", 2000}, &handler_);
    ASSERT_TRUE(b.ok()) << b.status().ToString();
    bus_ = std::move(b).value();
  }
  // The incoming transfers the transfer book lists, waiting up to 5 s for at least `n`.
  core::Json Incoming(size_t n) {
    core::Json in;
    for (int i = 0; i < 100; i++) {
      in = transfer_->Report()["incoming"];
      if (in.size() >= n) break;
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
    return in;
  }

  std::string dir_;
  core::Config config_;
  Stats stats_;
  net::BusHandler handler_;  // the test feeds Transfer itself
  std::unique_ptr<store::Store> store_;
  std::unique_ptr<net::Bus> bus_;
  std::unique_ptr<Transfer> transfer_;
};

TEST_F(TransferTest, AManifestThatArrivesBeforeAttachIsFetchedOnceAttached) {
  transfer_ = std::make_unique<Transfer>(config_, store_.get(), &stats_, [](core::WireModel&&) {});
  transfer_->OnManifest(Manifest("big"));  // what the bus delivered while the daemon was still starting
  OpenBus();
  transfer_->Attach(bus_.get());
  const core::Json in = Incoming(1);
  ASSERT_EQ(in.size(), 1u) << in.dump();
  EXPECT_EQ(in[0]["owner"], "robot-a");
  EXPECT_EQ(in[0]["learner"], "big");
  EXPECT_EQ(in[0]["state"], "fetching");
  EXPECT_EQ(stats_.Get("manifests_received"), 1u);
  EXPECT_EQ(stats_.Get("manifests_dropped"), 0u);
}

TEST_F(TransferTest, EarlyManifestsBeyondTheBoundAreCountedAsDropped) {
  transfer_ = std::make_unique<Transfer>(config_, store_.get(), &stats_, [](core::WireModel&&) {});
  for (size_t i = 0; i < Transfer::kMaxEarlyManifests + 2; i++) transfer_->OnManifest(Manifest("m" + std::to_string(i)));
  EXPECT_EQ(stats_.Get("manifests_dropped/before_attach"), 2u);
  EXPECT_EQ(stats_.Get("manifests_dropped"), 2u);
}

TEST_F(TransferTest, AHeldVersionIsNotFetchedAgainUnlessItsPayloadFileWasLost) {
  core::Model m;
  m.owner = "robot-a";
  m.learner = "big";
  m.kind = "property";
  m.version = 1;
  m.payload = core::Bytes(64 << 10, 7);  // large enough for a file of its own; only stored here
  const core::WireModel wire = core::Seal(m);
  ASSERT_TRUE(store_->PutModel(wire, false, "received").ok());
  transfer_ = std::make_unique<Transfer>(config_, store_.get(), &stats_, [](core::WireModel&&) {});
  OpenBus();
  transfer_->Attach(bus_.get());
  transfer_->OnManifest(Manifest("big"));  // version 1, held whole: ignored
  EXPECT_EQ(stats_.Get("manifests_received"), 0u);
  // What a power loss soon after the commit can leave: the row without its payload file.
  std::filesystem::remove(dir_ + "/b.db.blobs/models/" + wire.checksum);
  transfer_->OnManifest(Manifest("big"));
  const core::Json in = Incoming(1);
  ASSERT_EQ(in.size(), 1u) << in.dump();
  EXPECT_EQ(in[0]["state"], "fetching");
  EXPECT_EQ(stats_.Get("manifests_received"), 1u);
}

}  // namespace
}  // namespace rmx::daemon
