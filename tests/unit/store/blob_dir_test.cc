#include "store/blob_dir.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cstring>
#include <filesystem>
#include <fstream>

namespace rmx::store {
namespace {

namespace fs = std::filesystem;

const std::string kName(64, 'a');
const std::string kOther = std::string(63, '0') + "f";

class BlobDirTest : public ::testing::Test {
 protected:
  void SetUp() override {
    std::string tmpl = ::testing::TempDir() + "rmx_blobs_XXXXXX";
    ASSERT_NE(mkdtemp(tmpl.data()), nullptr) << std::strerror(errno);
    root_ = tmpl;
  }
  void TearDown() override {
    std::error_code ec;
    fs::remove_all(root_, ec);
  }
  BlobDir OpenOrDie() {
    auto d = BlobDir::Open(root_ + "/blobs");
    EXPECT_TRUE(d.ok()) << d.status().ToString();
    return std::move(d).value();
  }
  std::string root_;
};

TEST_F(BlobDirTest, WriteThenReadRoundTripsWithAndWithoutSyncAndLeavesNoTemporaryFile) {
  BlobDir d = OpenOrDie();
  core::Bytes data(100000);
  for (size_t i = 0; i < data.size(); i++) data[i] = uint8_t(i * 31 + 7);
  ASSERT_TRUE(d.Write(kName, data, false).ok());
  ASSERT_TRUE(d.Write(kOther, {}, true).ok());
  auto got = d.Read(kName, data.size());
  ASSERT_TRUE(got.ok()) << got.status().ToString();
  EXPECT_TRUE(*got == data);
  auto empty = d.Read(kOther, 0);
  ASSERT_TRUE(empty.ok()) << empty.status().ToString();
  EXPECT_TRUE(empty->empty());
  EXPECT_TRUE(d.Holds(kName, data.size()));
  EXPECT_FALSE(d.Holds(kName, data.size() - 1));
  std::vector<std::string> names, others;
  ASSERT_TRUE(d.List(&names, &others).ok());
  std::sort(names.begin(), names.end());
  EXPECT_EQ(names, (std::vector<std::string>{kOther, kName}));
  EXPECT_TRUE(others.empty());
  // Writing a name again replaces the file whole.
  ASSERT_TRUE(d.Write(kName, {1, 2, 3}, false).ok());
  EXPECT_TRUE(*d.Read(kName, 3) == (core::Bytes{1, 2, 3}));
}

TEST_F(BlobDirTest, NamesThatAreNotHexDigestsAreRefusedSoNoPathLeavesTheDirectory) {
  BlobDir d = OpenOrDie();
  for (const std::string& bad : {std::string("../") + std::string(61, 'a'), std::string(64, 'A'), std::string(63, 'a'),
                                std::string(65, 'a'), std::string(), std::string(63, 'a') + "/"}) {
    EXPECT_EQ(d.Write(bad, {1}, false).code(), Code::kInvalidArgument) << bad;
    EXPECT_EQ(d.Read(bad, 1).status().code(), Code::kInvalidArgument) << bad;
    EXPECT_EQ(d.Remove(bad).code(), Code::kInvalidArgument) << bad;
    EXPECT_FALSE(d.Holds(bad, 1)) << bad;
  }
  EXPECT_TRUE(fs::is_empty(root_ + "/blobs"));
  EXPECT_EQ(fs::directory_iterator(root_).operator*().path().filename(), "blobs");  // nothing beside it
}

TEST_F(BlobDirTest, AMissingFileIsNotFoundAndAShortOneCorrupt) {
  BlobDir d = OpenOrDie();
  EXPECT_EQ(d.Read(kName, 5).status().code(), Code::kNotFound);
  ASSERT_TRUE(d.Write(kName, {1, 2, 3}, false).ok());
  auto s = d.Read(kName, 5);
  EXPECT_EQ(s.status().code(), Code::kCorrupt);
  EXPECT_NE(s.status().message().find("holds 3 bytes, not 5"), std::string::npos) << s.status().ToString();
  ASSERT_TRUE(d.Remove(kName).ok());
  ASSERT_TRUE(d.Remove(kName).ok());  // already gone: Ok
  EXPECT_EQ(d.Read(kName, 3).status().code(), Code::kNotFound);
}

TEST_F(BlobDirTest, ListSetsApartEntriesThatAreNotBlobsAndRemoveOtherTakesOnlyPlainFiles) {
  BlobDir d = OpenOrDie();
  ASSERT_TRUE(d.Write(kName, {9}, false).ok());
  std::ofstream(root_ + "/blobs/" + kOther + ".tmp") << "cut short";
  fs::create_directory(root_ + "/blobs/subdir");
  std::vector<std::string> names, others;
  ASSERT_TRUE(d.List(&names, &others).ok());
  EXPECT_EQ(names, std::vector<std::string>{kName});
  std::sort(others.begin(), others.end());
  EXPECT_EQ(others, (std::vector<std::string>{kOther + ".tmp", "subdir"}));
  EXPECT_TRUE(d.RemoveOther(kOther + ".tmp").ok());
  EXPECT_FALSE(fs::exists(root_ + "/blobs/" + kOther + ".tmp"));
  EXPECT_EQ(d.RemoveOther("subdir").code(), Code::kInvalidArgument);
  EXPECT_EQ(d.RemoveOther("../blobs").code(), Code::kInvalidArgument);
  EXPECT_TRUE(fs::is_directory(root_ + "/blobs/subdir"));
}

TEST_F(BlobDirTest, OpenCreatesTheDirectoryOnceAndRefusesWhatIsNoDirectory) {
  OpenOrDie();
  EXPECT_TRUE(fs::is_directory(root_ + "/blobs"));
  EXPECT_TRUE(BlobDir::Open(root_ + "/blobs").ok());  // exists: reused
  std::ofstream(root_ + "/plain") << "x";
  EXPECT_EQ(BlobDir::Open(root_ + "/plain").status().code(), Code::kIo);
  EXPECT_EQ(BlobDir::Open(root_ + "/missing/blobs").status().code(), Code::kIo);
}

TEST_F(BlobDirTest, AWriteThatFailsLeavesNoTemporaryFile) {
  BlobDir d = OpenOrDie();
  // A directory under the final name makes the rename fail (also for root, who ignores permissions).
  fs::create_directory(root_ + "/blobs/" + kName);
  EXPECT_EQ(d.Write(kName, {1, 2}, false).code(), Code::kIo);
  std::vector<std::string> names, others;
  ASSERT_TRUE(d.List(&names, &others).ok());
  EXPECT_EQ(names, std::vector<std::string>{kName});  // the directory, as it was
  EXPECT_TRUE(others.empty());
  EXPECT_TRUE(fs::is_directory(root_ + "/blobs/" + kName));
}

}  // namespace
}  // namespace rmx::store
