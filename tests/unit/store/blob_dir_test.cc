#include "store/blob_dir.h"

#include <fcntl.h>
#include <gtest/gtest.h>
#include <sys/mman.h>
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

// Pages of the file at `path` in the page cache (mincore over a mapping of it); -1 when it cannot tell.
long ResidentPages(const std::string& path) {
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) return -1;
  const off_t size = ::lseek(fd, 0, SEEK_END);
  void* p = size > 0 ? ::mmap(nullptr, size_t(size), PROT_READ, MAP_SHARED, fd, 0) : MAP_FAILED;
  ::close(fd);
  if (p == MAP_FAILED) return -1;
  const long page = ::sysconf(_SC_PAGESIZE);
  std::vector<unsigned char> in((size_t(size) + size_t(page) - 1) / size_t(page));
  long resident = -1;
  if (::mincore(p, size_t(size), in.data()) == 0)
    resident = long(std::count_if(in.begin(), in.end(), [](unsigned char c) { return (c & 1) != 0; }));
  ::munmap(p, size_t(size));
  return resident;
}

// Writes the file's dirty pages out (what the kernel's writeback does in its own time).
void DataSync(const std::string& path) {
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  ASSERT_GE(fd, 0) << path << ": " << std::strerror(errno);
  EXPECT_EQ(::fdatasync(fd), 0) << std::strerror(errno);
  ::close(fd);
}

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

TEST_F(BlobDirTest, AnEvictingDirectoryDropsEachWrittenFileFromThePageCacheOnceItIsWrittenOut) {
  // Where the kernel ignores the hint (tmpfs keeps every page), there is nothing to test.
  const std::string probe = root_ + "/probe";
  std::ofstream(probe) << std::string(1 << 20, 'p');
  DataSync(probe);
  {
    const int fd = ::open(probe.c_str(), O_RDONLY | O_CLOEXEC);
    ASSERT_GE(fd, 0);
    ASSERT_EQ(::posix_fadvise(fd, 0, 0, POSIX_FADV_DONTNEED), 0);
    ::close(fd);
  }
  if (ResidentPages(probe) != 0) GTEST_SKIP() << "this file system keeps dropped pages (" << ResidentPages(probe) << ")";

  auto evicting = BlobDir::Open(root_ + "/evicting", /*evict_min_bytes=*/1 << 20);
  ASSERT_TRUE(evicting.ok()) << evicting.status().ToString();
  BlobDir keeping = OpenOrDie();
  core::Bytes data(1 << 20);
  for (size_t i = 0; i < data.size(); i++) data[i] = uint8_t(i * 131 + 3);
  const std::string a = std::string(64, '1'), b = std::string(64, '2'), c = std::string(64, '3');
  const std::string path_a = root_ + "/evicting/" + a, path_b = root_ + "/evicting/" + b;

  ASSERT_TRUE(evicting->Write(a, data, false).ok());
  EXPECT_GT(ResidentPages(path_a), 0) << "the file just written stays until the next one";
  DataSync(path_a);  // its writeback done, as it usually is by the next write
  ASSERT_TRUE(evicting->Write(b, data, false).ok());
  EXPECT_EQ(ResidentPages(path_a), 0) << "the next write drops the written-out file";
  EXPECT_GT(ResidentPages(path_b), 0);
  DataSync(path_b);
  // A synced write is clean at once: it goes straight away, and so does the file before it.
  ASSERT_TRUE(evicting->Write(c, data, true).ok());
  EXPECT_EQ(ResidentPages(root_ + "/evicting/" + c), 0);
  EXPECT_EQ(ResidentPages(path_b), 0);
  // Dropped from the cache is not lost: each reads back whole.
  for (const std::string& name : {a, b, c}) {
    auto got = evicting->Read(name, data.size());
    ASSERT_TRUE(got.ok()) << got.status().ToString();
    EXPECT_TRUE(*got == data) << name;
  }

  // A smaller file stays cached, and does not count as the previous one.
  const std::string small = std::string(64, '4');
  ASSERT_TRUE(evicting->Write(a, data, false).ok());
  DataSync(path_a);
  ASSERT_TRUE(evicting->Write(small, core::Bytes(data.begin(), data.end() - 1), true).ok());
  EXPECT_GT(ResidentPages(root_ + "/evicting/" + small), 0);
  EXPECT_GT(ResidentPages(path_a), 0);
  ASSERT_TRUE(evicting->Write(b, data, false).ok());
  EXPECT_EQ(ResidentPages(path_a), 0);

  // Without evict_min_bytes (the store's chunk directory) files stay cached, written out or not.
  ASSERT_TRUE(keeping.Write(a, data, false).ok());
  DataSync(root_ + "/blobs/" + a);
  ASSERT_TRUE(keeping.Write(b, data, true).ok());
  EXPECT_GT(ResidentPages(root_ + "/blobs/" + a), 0);
  EXPECT_GT(ResidentPages(root_ + "/blobs/" + b), 0);
}

}  // namespace
}  // namespace rmx::store
