#include "core/config.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <optional>
#include <string>
#include <variant>

#include "unit/core/test_util.h"

namespace rmx::core {
namespace {

namespace fs = std::filesystem;
using test::Contains;
using test::IsError;

// Every field given except those whose defaults are under test.
constexpr const char* kFull = R"({
  "robot_id": "robot-a",
  "domains": {"color.rgb": ["r", "g", "b"], "range.laser": ["d"]},
  "learners": [
    {"name": "color", "kind": "property", "domain": "color.rgb", "seed": 5,
     "options": {"k": 3, "rate": 0.25, "mode": "fast", "verbose": true}},
    {"name": "range", "kind": "regressor", "domain": "range.laser"}
  ],
  "sources": [
    {"type": "sim", "learner": "color", "profile": "rgb-camera", "seed": 7, "instances_per_property": 40}
  ]
})";

// A minimal valid config with `extra` spliced into its top-level object.
std::string With(const std::string& extra) {
  return R"({"robot_id": "robot-a", "domains": {"color.rgb": ["r", "g", "b"]},
             "learners": [{"name": "color", "kind": "property", "domain": "color.rgb"}])" +
         (extra.empty() ? "" : ", " + extra) + "}";
}

// Config errors are one line, "<field>: <problem>", with the field first.
::testing::AssertionResult IsConfigError(const std::string& text, const std::string& field,
                                         const std::string& problem = "") {
  Result<Config> c = ParseConfig(text);
  ::testing::AssertionResult r = IsError(c, Code::kInvalidArgument, problem);
  if (!r) return r;
  const std::string& msg = c.status().message();
  if (msg.find('\n') != std::string::npos) return ::testing::AssertionFailure() << "not one line: " << msg;
  if (msg.rfind(field + ": ", 0) != 0)
    return ::testing::AssertionFailure() << "does not start with \"" << field << ": \": " << msg;
  return ::testing::AssertionSuccess() << msg;
}

TEST(Config, FullConfigParsesWithDefaultsApplied) {
  Result<Config> r = ParseConfig(kFull);
  ASSERT_TRUE(r.ok()) << r.status().ToString();
  const Config& c = *r;
  EXPECT_EQ(c.robot_id, "robot-a");
  EXPECT_EQ(c.domain, 0);
  EXPECT_EQ(c.dds_config, "");
  EXPECT_EQ(c.store, "rmx-robot-a.db");
  EXPECT_EQ(c.log_level, "info");
  EXPECT_EQ(c.liveliness_lease_ms, 2000);
  EXPECT_EQ(c.merge_policy, core::MergePolicy::kAuto);
  EXPECT_TRUE(c.train_auto);
  EXPECT_TRUE(c.publish_on_train);
  EXPECT_EQ(c.chunk_retention_s, 7 * 24 * 3600);
  ASSERT_EQ(c.domains.size(), 2u);
  EXPECT_EQ(c.domains.at("color.rgb"), (std::vector<std::string>{"r", "g", "b"}));  // order kept
  EXPECT_EQ(c.domains.at("range.laser"), (std::vector<std::string>{"d"}));

  ASSERT_EQ(c.learners.size(), 2u);
  const LearnerConfig& color = c.learners[0];
  EXPECT_EQ(color.name, "color");
  EXPECT_EQ(color.kind, "property");
  EXPECT_EQ(color.domain, "color.rgb");
  EXPECT_EQ(color.seed, 5u);
  ASSERT_EQ(color.options.size(), 4u);
  // Option values keep their JSON type; ResolveOptions checks them against the kind's specs later.
  EXPECT_EQ(std::get<int64_t>(color.options.at("k")), 3);
  EXPECT_EQ(std::get<double>(color.options.at("rate")), 0.25);
  EXPECT_EQ(std::get<std::string>(color.options.at("mode")), "fast");
  EXPECT_EQ(std::get<bool>(color.options.at("verbose")), true);
  EXPECT_EQ(c.learners[1].seed, 1u);
  EXPECT_TRUE(c.learners[1].options.empty());

  ASSERT_EQ(c.sources.size(), 1u);
  const SourceConfig& s = c.sources[0];
  EXPECT_EQ(s.type, "sim");
  EXPECT_EQ(s.learner, "color");
  EXPECT_EQ(s.profile, "rgb-camera");
  EXPECT_EQ(s.seed, 7u);
  EXPECT_EQ(s.sensor_seed, 0u);
  EXPECT_EQ(s.instances_per_property, 40);
  EXPECT_EQ(s.world_objects, 34);

  ASSERT_NE(c.FindLearner("range"), nullptr);
  EXPECT_EQ(c.FindLearner("range")->kind, "regressor");
  EXPECT_EQ(c.FindLearner("nope"), nullptr);
}

TEST(Config, OnlyRobotIdIsRequired) {
  Result<Config> r = ParseConfig(R"({"robot_id": "solo"})");
  ASSERT_TRUE(r.ok()) << r.status().ToString();
  EXPECT_EQ(r->store, "rmx-solo.db");
  EXPECT_TRUE(r->domains.empty());
  EXPECT_TRUE(r->learners.empty());
  EXPECT_TRUE(r->sources.empty());
}

TEST(Config, SecurityDefaultsOffAndNeedsATeamDirectory) {
  Result<Config> plain = ParseConfig(R"({"robot_id": "solo"})");
  ASSERT_TRUE(plain.ok());
  EXPECT_TRUE(plain->security.team_dir.empty());
  EXPECT_FALSE(plain->security.require_signatures);
  EXPECT_FALSE(plain->security.dds);
  Result<Config> on = ParseConfig(R"({"robot_id": "a", "security": {"team_dir": "/etc/rmx/team", "dds": true,
      "require_signatures": true}})");
  ASSERT_TRUE(on.ok()) << on.status().ToString();
  EXPECT_EQ(on->security.team_dir, "/etc/rmx/team");
  EXPECT_TRUE(on->security.dds);
  EXPECT_TRUE(on->security.require_signatures);
  for (const char* text : {R"({"robot_id": "a", "security": {"require_signatures": true}})",
                           R"({"robot_id": "a", "security": {"dds": true}})"}) {
    Result<Config> r = ParseConfig(text);
    EXPECT_TRUE(IsError(r, Code::kInvalidArgument, "security.team_dir")) << text;
  }
  EXPECT_FALSE(ParseConfig(R"({"robot_id": "a", "security": {"team-dir": "x"}})").ok());  // a typo is an error
}

TEST(Config, ExplicitValuesOverrideDefaults) {
  Result<Config> r = ParseConfig(With(R"("domain": 232, "dds_config": "cyclone.xml", "store": "/tmp/a.db",
      "log_level": "debug", "liveliness_lease_ms": 100, "merge": {"policy": "off"},
      "train": {"auto": false}, "publish": {"on_train": false}, "history": {"keep_versions": 3},
      "transfer": {"chunk_retention_s": 0})"));
  ASSERT_TRUE(r.ok()) << r.status().ToString();
  EXPECT_EQ(r->domain, 232);
  EXPECT_EQ(r->dds_config, "cyclone.xml");
  EXPECT_EQ(r->store, "/tmp/a.db");
  EXPECT_EQ(r->log_level, "debug");
  EXPECT_EQ(r->liveliness_lease_ms, 100);
  EXPECT_EQ(r->merge_policy, core::MergePolicy::kOff);
  EXPECT_FALSE(r->train_auto);
  EXPECT_FALSE(r->publish_on_train);
  EXPECT_EQ(r->keep_versions, 3);
  EXPECT_EQ(r->chunk_retention_s, 0);
}

TEST(Config, LearnerCorrespondenceParsesAndMustHoldNames) {
  // Not With(): its domains and learners would be keys given twice.
  Result<Config> r = ParseConfig(R"({"robot_id": "robot-a", "domains": {"arm": ["a"]}, "learners": [{"name": "q",
      "kind": "q-reuse", "domain": "arm", "correspondence": {"shoulder_roll": "elbow_roll"}}]})");
  ASSERT_TRUE(r.ok()) << r.status().ToString();
  EXPECT_EQ(r->learners[0].correspondence.at("shoulder_roll"), "elbow_roll");
  Result<Config> bad = ParseConfig(R"({"robot_id": "robot-a", "domains": {"arm": ["a"]}, "learners": [{"name": "q",
      "kind": "q-reuse", "domain": "arm", "correspondence": {"shoulder_roll": 3}}]})");
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.status().message().find("correspondence"), std::string::npos) << bad.status().message();
}

TEST(Config, LearnerMergeFromDefaultsToAnyPeer) {
  Result<Config> any = ParseConfig(With(""));
  ASSERT_TRUE(any.ok()) << any.status().ToString();
  EXPECT_TRUE(any->learners[0].merge_from.empty());
  Result<Config> some = ParseConfig(R"({"robot_id": "a", "domains": {"d": ["x"]},
      "learners": [{"name": "c", "kind": "property", "domain": "d", "merge_from": ["robot-b", "robot-c"]}]})");
  ASSERT_TRUE(some.ok()) << some.status().ToString();
  EXPECT_EQ(some->learners[0].merge_from, (std::vector<std::string>{"robot-b", "robot-c"}));
  EXPECT_TRUE(IsConfigError(R"({"robot_id": "a", "domains": {"d": ["x"]},
      "learners": [{"name": "c", "kind": "property", "domain": "d", "merge_from": "robot-b"}]})",
                            "learners[0].merge_from", "must be an array"));
}

TEST(Config, EmptySectionObjectsKeepDefaults) {
  Result<Config> r = ParseConfig(With(R"("merge": {}, "train": {}, "publish": {})"));
  ASSERT_TRUE(r.ok()) << r.status().ToString();
  EXPECT_EQ(r->merge_policy, core::MergePolicy::kAuto);
  EXPECT_TRUE(r->train_auto);
  EXPECT_TRUE(r->publish_on_train);
}

TEST(ConfigErrors, UnknownTopLevelKeySuggestsTheClosestKnownOne) {
  EXPECT_TRUE(IsConfigError(R"({"robot_idd": "a"})", "robot_idd", R"(unknown key (did you mean "robot_id"?))"));
  EXPECT_TRUE(IsConfigError(With(R"("lerners": [])"), "lerners", R"(did you mean "learners"?)"));
  // Nothing close: no suggestion.
  Result<Config> far = ParseConfig(With(R"("zzzzzzzz": 1)"));
  EXPECT_TRUE(IsConfigError(With(R"("zzzzzzzz": 1)"), "zzzzzzzz", "unknown key"));
  EXPECT_FALSE(Contains(far.status().message(), "did you mean"));
}

TEST(ConfigErrors, WrongType) {
  EXPECT_TRUE(IsConfigError(With(R"("domain": "3")"), "domain", "must be an integer, not string"));
  EXPECT_TRUE(IsConfigError(With(R"("domain": 3.5)"), "domain", "must be an integer"));
  EXPECT_TRUE(IsConfigError(R"({"robot_id": 7})", "robot_id", "must be a string"));
  EXPECT_TRUE(IsConfigError(With(R"("train": {"auto": "yes"})"), "train.auto", "must be true or false"));
  EXPECT_TRUE(IsConfigError(With(R"("sources": {})"), "sources", "must be an array"));
  EXPECT_TRUE(IsConfigError("[1, 2]", "(top level)", "must be an object"));
}

TEST(ConfigErrors, MissingRobotId) {
  EXPECT_TRUE(IsConfigError(R"({"domain": 3})", "robot_id", "missing required field"));
  EXPECT_TRUE(IsConfigError("{}", "robot_id", "missing required field"));
}

TEST(ConfigErrors, OutOfRange) {
  EXPECT_TRUE(IsConfigError(With(R"("domain": 300)"), "domain", "value 300 is out of range [0, 232]"));
  EXPECT_TRUE(IsConfigError(With(R"("domain": -1)"), "domain", "out of range"));
  EXPECT_TRUE(IsConfigError(With(R"("liveliness_lease_ms": 99)"), "liveliness_lease_ms", "out of range"));
}

TEST(ConfigErrors, BadChoice) {
  EXPECT_TRUE(IsConfigError(With(R"("log_level": "verbose")"), "log_level",
                            R"(unknown value "verbose" (one of: trace, debug, info, warn, error))"));
  EXPECT_TRUE(IsConfigError(With(R"("merge": {"policy": "always"})"), "merge.policy", "unknown value \"always\""));
}

TEST(ConfigErrors, LearnerDomainMustBeDeclared) {
  EXPECT_TRUE(IsConfigError(
      R"({"robot_id": "a", "learners": [{"name": "color", "kind": "property", "domain": "color.hsv"}]})",
      "learners[0].domain", R"("color.hsv" is not declared under domains)"));
}

TEST(ConfigErrors, DuplicateLearnerName) {
  EXPECT_TRUE(IsConfigError(R"({"robot_id": "a", "domains": {"d": ["x"]}, "learners": [
      {"name": "color", "kind": "property", "domain": "d"},
      {"name": "color", "kind": "other", "domain": "d"}]})",
                            "learners[1].name", R"(learner "color" is defined twice)"));
}

TEST(ConfigErrors, SourceMustNameAnExistingLearner) {
  EXPECT_TRUE(IsConfigError(With(R"("sources": [{"type": "sim", "learner": "colour", "profile": "rgb-camera"}])"),
                            "sources[0].learner", R"(no learner named "colour")"));
}

TEST(ConfigErrors, NamesMustMatchTheirPattern) {
  EXPECT_TRUE(IsConfigError(R"({"robot_id": "a", "domains": {"d": ["x"]},
      "learners": [{"name": "my color!", "kind": "property", "domain": "d"}]})",
                            "learners[0].name", "does not match"));
  EXPECT_TRUE(IsConfigError(R"({"robot_id": "robot a"})", "robot_id", "does not match"));
  EXPECT_TRUE(IsConfigError(R"({"robot_id": ""})", "robot_id", "does not match"));
  EXPECT_TRUE(IsConfigError(R"({"robot_id": ")" + std::string(65, 'r') + R"("})", "robot_id", "does not match"));
  EXPECT_TRUE(ParseConfig(R"({"robot_id": ")" + std::string(64, 'r') + R"("})").ok());
}

TEST(ConfigErrors, NestedUnknownKeyHasItsFullPath) {
  EXPECT_TRUE(IsConfigError(R"({"robot_id": "a", "domains": {"d": ["x"]},
      "learners": [{"name": "color", "kindd": "property", "domain": "d"}]})",
                            "learners[0].kindd", R"(did you mean "kind"?)"));
  EXPECT_TRUE(IsConfigError(With(R"("merge": {"polcy": "auto"})"), "merge.polcy", R"(did you mean "policy"?)"));
}

TEST(ConfigErrors, NestedMissingAndMistypedFields) {
  EXPECT_TRUE(IsConfigError(R"({"robot_id": "a", "domains": {"d": ["x"]}, "learners": [{"name": "c", "domain": "d"}]})",
                            "learners[0].kind", "missing required field"));
  EXPECT_TRUE(IsConfigError(R"({"robot_id": "a", "domains": {"d": ["x", 2]}})", "domains.d[1]", "must be a string"));
  EXPECT_TRUE(IsConfigError(With(R"("sources": [{"type": "real", "learner": "color", "profile": "p"}])"),
                            "sources[0].type", "unknown value \"real\""));
}

TEST(ConfigErrors, DomainDimensionsMustBeNonEmptyAndDistinct) {
  EXPECT_TRUE(IsConfigError(R"({"robot_id": "a", "domains": {"d": []}})", "domains.d", "at least one dimension"));
  EXPECT_TRUE(IsConfigError(R"({"robot_id": "a", "domains": {"d": ["x", "x"]}})", "domains.d", "repeat"));
}

TEST(ConfigErrors, InvalidJson) {
  for (const char* text : {"", "{", R"({"robot_id": "a",})", "robot_id: a"}) {
    Result<Config> c = ParseConfig(text);
    EXPECT_TRUE(IsError(c, Code::kInvalidArgument, "not valid JSON")) << "input: " << text;
    if (!c.ok()) {
      EXPECT_EQ(c.status().message().find('\n'), std::string::npos) << c.status().message();
    }
  }
}

// Issue 22, repro 10: nlohmann keeps the last of two equal keys, so a config could say two things.
TEST(ConfigErrors, AKeyGivenTwiceIsRefusedWithItsPath) {
  EXPECT_TRUE(IsConfigError(R"({"robot_id": "a", "robot_id": "b"})", "robot_id", "key given twice"));
  EXPECT_TRUE(IsConfigError(R"({"robot_id": "a", "merge": {"policy": "auto", "policy": "off"}})", "merge.policy",
                            "key given twice"));
  EXPECT_TRUE(IsConfigError(R"({"robot_id": "a", "domains": {"c": ["r"]}, "learners": [
      {"name": "x", "kind": "property", "domain": "c"},
      {"name": "y", "kind": "property", "domain": "c", "options": {"k": 1, "k": 2}}]})",
                            "learners[1].options.k", "key given twice"));
  // Equal keys in different objects are fine.
  EXPECT_TRUE(ParseConfig(R"({"robot_id": "a", "merge": {"policy": "off"}, "train": {"auto": true},
      "publish": {"on_train": true}, "shared_context": {"keep": 10}, "history": {"keep_versions": 1}})").ok());
}

TEST(ConfigErrors, AnEmptyStoreIsRefusedNamingTheField) {
  EXPECT_TRUE(IsConfigError(With(R"("store": "")"), "store", "must not be empty"));
}

TEST(ConfigErrors, ValuesInMessagesStayOnOneLineAndShort) {
  EXPECT_TRUE(IsConfigError(R"({"robot_id": "a\nb"})", "robot_id", R"("a\nb" does not match)"));
  const std::string long_id(300, 'x');
  Result<Config> c = ParseConfig(R"({"robot_id": ")" + long_id + R"("})");
  EXPECT_TRUE(IsError(c, Code::kInvalidArgument, "... (300 bytes) does not match"));
}

TEST(Config, LimitsHaveDefaultsAndBoundWhatDdsMayAllocate) {
  Result<Config> c = ParseConfig(With(""));
  ASSERT_TRUE(c.ok()) << c.status().ToString();
  EXPECT_EQ(c->limits.model_sample_bytes, uint64_t(64) << 20);
  EXPECT_EQ(c->limits.command_bytes, uint64_t(16) << 20);
  EXPECT_EQ(c->limits.peer_store_bytes, uint64_t(2) << 30);
  EXPECT_EQ(c->limits.csv_line_bytes, uint64_t(1) << 20);
  EXPECT_EQ(c->limits.csv_field_bytes, uint64_t(64) << 10);
  EXPECT_EQ(c->limits.DdsSampleBytes(), (uint64_t(64) << 20) + (64 << 10));
  Result<Config> small = ParseConfig(With(R"("limits": {"model_sample_bytes": 1048576, "command_bytes": 4194304},
      "transfer": {"chunked_min_bytes": 65536})"));
  ASSERT_TRUE(small.ok()) << small.status().ToString();
  EXPECT_EQ(small->limits.DdsSampleBytes(), (uint64_t(4) << 20) + (64 << 10));
}

TEST(ConfigErrors, LimitsMustAgreeWithEachOtherAndTheTransfer) {
  EXPECT_TRUE(IsConfigError(With(R"("limits": {"model_sample_bytes": 65536})"), "transfer.chunked_min_bytes",
                            "neither whole nor chunked"));
  EXPECT_TRUE(IsConfigError(With(R"("limits": {"csv_line_bytes": 2048, "csv_field_bytes": 4096})"),
                            "limits.csv_field_bytes", "more than limits.csv_line_bytes"));
  EXPECT_TRUE(IsConfigError(With(R"("limits": {"command_bytes": 100})"), "limits.command_bytes", "out of range"));
}

// Issue 22, repro 9: flags are checked as the file's fields are, and name the flag.
TEST(ConfigOverridesTest, FlagsAreCheckedLikeTheFileAndNameTheFlag) {
  auto with = [](ConfigOverrides o) { return ParseConfig(With(""), o); };
  for (const std::string& bad : std::vector<std::string>{"a/b", "a b", "a\nb", std::string(300, 'r')}) {
    Result<Config> c = with({bad, {}, {}, {}});
    EXPECT_TRUE(IsError(c, Code::kInvalidArgument, "--robot-id: ")) << bad;
    if (!c.ok()) {
      EXPECT_EQ(c.status().message().find('\n'), std::string::npos) << c.status().message();
    }
  }
  EXPECT_TRUE(IsError(with({"", {}, {}, {}}), Code::kInvalidArgument, "--robot-id: must not be empty"));
  EXPECT_TRUE(IsError(with({{}, "", {}, {}}), Code::kInvalidArgument, "--store: must not be empty"));
  EXPECT_TRUE(IsError(with({{}, {}, 233, {}}), Code::kInvalidArgument, "--domain: value 233 is out of range"));
  EXPECT_TRUE(IsError(with({{}, {}, {}, "loud"}), Code::kInvalidArgument, "--log-level: unknown value"));
  Result<Config> good = with({"robot-z", {}, 7, "debug"});
  ASSERT_TRUE(good.ok()) << good.status().ToString();
  EXPECT_EQ(good->robot_id, "robot-z");
  EXPECT_EQ(good->store, "rmx-robot-z.db");  // the default store follows the robot id given
  EXPECT_EQ(good->domain, 7);
  EXPECT_EQ(good->log_level, "debug");
}

class ConfigFile : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("rmx_config_test_" + std::to_string(getpid()));
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string Write(const std::string& name, const std::string& text) {
    const fs::path p = dir_ / name;
    std::ofstream(p) << text;
    return p.string();
  }
  fs::path dir_;
};

TEST_F(ConfigFile, LoadsAValidFile) {
  Result<Config> c = LoadConfig(Write("a.json", kFull));
  ASSERT_TRUE(c.ok()) << c.status().ToString();
  EXPECT_EQ(c->robot_id, "robot-a");
}

TEST_F(ConfigFile, MissingFileIsIo) {
  const std::string path = (dir_ / "absent.json").string();
  EXPECT_TRUE(IsError(LoadConfig(path), Code::kIo, path));
}

TEST_F(ConfigFile, AFolderIsIoNotInvalidJson) {
  EXPECT_TRUE(IsError(LoadConfig(dir_.string()), Code::kIo, "is a directory"));
}

TEST_F(ConfigFile, ErrorsNameTheFile) {
  const std::string path = Write("bad.json", R"({"robot_id": "a", "domain": 300})");
  EXPECT_TRUE(IsError(LoadConfig(path), Code::kInvalidArgument, path + ": domain: value 300 is out of range"));
}

TEST(ConfigSchema, ReferenceHasARowPerFieldPath) {
  const std::string ref = SchemaReference(ConfigSchema());
  EXPECT_TRUE(Contains(ref, "| `learners[].kind` | string | yes |"));
  EXPECT_TRUE(Contains(ref, "| `robot_id` | string | yes |"));
  EXPECT_TRUE(Contains(ref, "| `domain` | integer | no | `0` |"));
  EXPECT_TRUE(Contains(ref, "| `merge.policy` |"));
  EXPECT_TRUE(Contains(ref, "| `sources[].instances_per_property` |"));
  EXPECT_TRUE(Contains(ref, "| `domains.<name>` | array |"));
  EXPECT_TRUE(Contains(ref, "| `learners[].options.<name>` | any |"));
}

// The source tree's root: the one this binary was built from (a build tree may be anywhere), else
// the first directory holding config/demo, walking up from the working directory and then from the
// test binary.
std::optional<fs::path> SourceDir() {
  std::error_code ec;
#ifdef RMX_SOURCE_DIR
  if (fs::is_directory(fs::path(RMX_SOURCE_DIR) / "config" / "demo", ec)) return fs::path(RMX_SOURCE_DIR);
#endif
  std::vector<fs::path> starts = {fs::current_path()};
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  if (!ec) starts.push_back(exe.parent_path());
  for (fs::path p : starts) {
    for (p = fs::absolute(p); !p.empty(); p = p.parent_path()) {
      if (fs::is_directory(p / "config" / "demo", ec)) return p;
      if (p == p.root_path()) break;
    }
  }
  return std::nullopt;
}

TEST(ConfigDemo, EveryDemoConfigParses) {
  const std::optional<fs::path> root = SourceDir();
  ASSERT_TRUE(root) << "no config/demo above " << fs::current_path();
  int parsed = 0;
  for (const auto& entry : fs::directory_iterator(*root / "config" / "demo")) {
    if (entry.path().extension() != ".json") continue;
    Result<Config> c = LoadConfig(entry.path().string());
    EXPECT_TRUE(c.ok()) << c.status().ToString();
    parsed++;
  }
  EXPECT_GT(parsed, 0) << "no .json files in " << (*root / "config" / "demo");
}

}  // namespace
}  // namespace rmx::core

namespace rmx::core {
namespace {

TEST(Config, ImageDomainsExpandToPixelsAndLearnersNameTheirTeacher) {
  auto c = ParseConfig(R"({"robot_id": "r",
    "image_domains": {"camera": {"width": 4, "height": 3, "channels": 4}},
    "learners": [{"name": "objects", "kind": "image-classifier", "domain": "camera", "teacher": "robot-a/objects"}]})");
  ASSERT_TRUE(c.ok()) << c.status().ToString();
  ASSERT_EQ(c->domains.at("camera").size(), 48u);
  EXPECT_EQ(c->domains.at("camera").front(), "px0");
  EXPECT_EQ(c->domains.at("camera").back(), "px47");
  EXPECT_EQ(c->learners[0].teacher, "robot-a/objects");
  EXPECT_EQ(ImageDomainDimensions(2, 2, 3).size(), 12u);
  // Defaults: 3 channels, no teacher.
  auto d = ParseConfig(R"({"robot_id": "r", "image_domains": {"cam": {"width": 2, "height": 2}},
    "learners": [{"name": "o", "kind": "image-classifier", "domain": "cam"}]})");
  ASSERT_TRUE(d.ok()) << d.status().ToString();
  EXPECT_EQ(d->domains.at("cam").size(), 12u);
  EXPECT_EQ(d->learners[0].teacher, "");
}

TEST(Config, BadImageDomainsNameTheField) {
  EXPECT_TRUE(IsError(ParseConfig(R"({"robot_id": "r", "image_domains": {"cam": {"width": 2}}})"), Code::kInvalidArgument,
                      "image_domains.cam"));
  EXPECT_TRUE(IsError(ParseConfig(R"({"robot_id": "r", "image_domains": {"cam": {"width": 2, "height": 2, "channels": 2}}})"),
                      Code::kInvalidArgument, "image_domains.cam.channels"));
  EXPECT_TRUE(IsError(ParseConfig(R"({"robot_id": "r", "domains": {"cam": ["a"]},
                                      "image_domains": {"cam": {"width": 2, "height": 2}}})"),
                      Code::kInvalidArgument, "also declared under domains"));
}

}  // namespace
}  // namespace rmx::core
