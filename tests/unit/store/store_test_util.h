// Helpers shared by the store's tests: envelopes and payloads made from a seed, raw file access, SQL
// on a store file behind the Store's back, and a fixture with a temporary directory.
#pragma once

#include <gtest/gtest.h>
#include <sqlite3.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <random>
#include <string>
#include <vector>

#include "core/model.h"
#include "store/store.h"

namespace rmx::store::test {

namespace fs = std::filesystem;

inline core::Bytes Pattern(size_t size, uint64_t seed) {
  core::Bytes b(size);
  std::mt19937_64 rng(seed);
  for (auto& byte : b) byte = uint8_t(rng());
  return b;
}

inline core::WireModel MakeWire(const std::string& owner, const std::string& learner, uint64_t version,
                         core::Bytes payload = {1, 2, 3}) {
  core::Model m;
  m.owner = owner;
  m.learner = learner;
  m.kind = "property";
  m.version = version;
  m.schema = 2;
  m.feature_space = {"r", "g", "b"};
  m.provenance.chain_depth = 1;
  m.provenance.notes["labelled_by"] = "alice";
  m.payload = std::move(payload);
  return core::Seal(m);
}

inline void ExpectSameWire(const core::WireModel& a, const core::WireModel& b) {
  EXPECT_EQ(a.owner, b.owner);
  EXPECT_EQ(a.learner, b.learner);
  EXPECT_EQ(a.kind, b.kind);
  EXPECT_EQ(a.version, b.version);
  EXPECT_EQ(a.schema, b.schema);
  EXPECT_EQ(a.checksum, b.checksum);
  EXPECT_TRUE(a.meta == b.meta);
  EXPECT_TRUE(a.payload == b.payload);
}

inline std::string Ids(const std::vector<StoredModel>& models) {
  std::string out;
  for (const auto& m : models) out += (out.empty() ? "" : " ") + core::ModelId(m.wire.owner, m.wire.learner, m.wire.version);
  return out;
}

inline bool SameBits(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b) {
  return a.rows() == b.rows() && a.cols() == b.cols() &&
         std::memcmp(a.data(), b.data(), size_t(a.size()) * sizeof(double)) == 0;
}

inline std::string ReadFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

inline void WriteFile(const std::string& path, const std::string& bytes) {
  std::ofstream(path, std::ios::binary) << bytes;
}

// Runs SQL on a database file directly, bypassing Store, to build foreign or altered files.
// Returns the first column of the last row ("" when none), or "error: ...".
inline std::string RawSql(const std::string& path, const std::string& sql) {
  sqlite3* db = nullptr;
  std::string last;
  if (sqlite3_open(path.c_str(), &db) != SQLITE_OK) last = std::string("error: ") + sqlite3_errmsg(db);
  char* err = nullptr;
  auto cb = [](void* out, int n, char** values, char**) {
    *static_cast<std::string*>(out) = n > 0 && values[0] ? values[0] : "";
    return 0;
  };
  if (last.empty() && sqlite3_exec(db, sql.c_str(), cb, &last, &err) != SQLITE_OK) last = std::string("error: ") + err;
  sqlite3_free(err);
  sqlite3_close(db);
  return last;
}

class StoreTest : public ::testing::Test {
 protected:
  void SetUp() override {
    std::string tmpl = ::testing::TempDir() + "rmx_store_XXXXXX";
    ASSERT_NE(mkdtemp(tmpl.data()), nullptr) << std::strerror(errno);
    dir_ = tmpl;
  }
  void TearDown() override {
    std::error_code ec;
    fs::permissions(dir_, fs::perms::owner_all, ec);
    fs::remove_all(dir_, ec);
  }
  std::string Path(const std::string& name = "store.db") const { return dir_ + "/" + name; }
  std::unique_ptr<Store> OpenOrDie(const std::string& path) {
    auto s = Store::Open(path);
    EXPECT_TRUE(s.ok()) << s.status().ToString();
    return s.ok() ? std::move(s).value() : nullptr;
  }

  std::string dir_;
};

}  // namespace rmx::store::test
