#include "core/model.h"

#include <gtest/gtest.h>

#include <cctype>
#include <cstdint>
#include <functional>
#include <limits>
#include <string>
#include <vector>

#include "core/cbor.h"
#include "unit/core/test_util.h"

namespace rmx::core {
namespace {

using test::IsError;

Model MakeModel(Bytes payload = {0xa1, 0x61, 0x6b, 0x01}) {  // CBOR {"k": 1}
  Model m;
  m.owner = "robot-a";
  m.learner = "color";
  m.kind = "property";
  m.version = 7;
  m.schema = 2;
  m.feature_space = {"r", "g", "b"};
  m.provenance.sources = {{"robot-b", "color", 3, "robot-b:property@1"}, {"robot-c", "shade", 12, ""}};
  m.provenance.chain_depth = 2;
  m.provenance.notes = {{"labelled_by", "alice"}, {"holdout_accuracy", "0.93"}};
  m.payload = std::move(payload);
  return m;
}

void ExpectSameModel(const Model& a, const Model& b) {
  EXPECT_EQ(a.owner, b.owner);
  EXPECT_EQ(a.learner, b.learner);
  EXPECT_EQ(a.kind, b.kind);
  EXPECT_EQ(a.version, b.version);
  EXPECT_EQ(a.schema, b.schema);
  EXPECT_EQ(a.feature_space, b.feature_space);
  EXPECT_EQ(a.provenance, b.provenance);
  EXPECT_EQ(a.payload, b.payload);
}

// A sealed model whose meta was replaced by `meta`, with a checksum that matches again: what a
// well-meaning (newer or buggy) peer would send.
WireModel ResealedWithMeta(Bytes meta) {
  WireModel w = Seal(MakeModel());
  w.meta = std::move(meta);
  w.checksum = ComputeChecksum(w);
  return w;
}

Json ValidMetaJson() {
  return {{"v", 1},
          {"features", {"r", "g", "b"}},
          {"provenance", {{"sources", Json::array()}, {"depth", 0}, {"notes", Json::object()}}}};
}

TEST(ModelEnvelope, SealCopiesTheHeaderFieldsAndPayload) {
  const Model m = MakeModel();
  const WireModel w = Seal(m);
  EXPECT_EQ(w.owner, "robot-a");
  EXPECT_EQ(w.learner, "color");
  EXPECT_EQ(w.kind, "property");
  EXPECT_EQ(w.version, 7u);
  EXPECT_EQ(w.schema, 2u);
  EXPECT_EQ(w.payload, m.payload);
  EXPECT_EQ(w.checksum, ComputeChecksum(w));
  EXPECT_EQ(w.checksum.size(), 64u);
  EXPECT_EQ(w.ByteSize(), w.meta.size() + w.payload.size());
}

TEST(ModelEnvelope, MetaIsCborWithTheEnvelopeVersion) {
  const WireModel w = Seal(MakeModel());
  Result<Json> meta = FromCbor(w.meta);
  ASSERT_TRUE(meta.ok()) << meta.status().ToString();
  EXPECT_EQ((*meta)["v"], kEnvelopeVersion);
  EXPECT_EQ((*meta)["features"], Json({"r", "g", "b"}));
  EXPECT_EQ((*meta)["provenance"]["depth"], 2);
}

TEST(ModelEnvelope, OpenInvertsSeal) {
  const Model m = MakeModel();
  Result<Model> back = Open(Seal(m));
  ASSERT_TRUE(back.ok()) << back.status().ToString();
  ExpectSameModel(*back, m);
}

TEST(ModelEnvelope, RoundTripOfAnEmptyModel) {
  Model m;
  m.owner = "r";
  m.learner = "l";
  m.kind = "k";  // no features, no provenance, no payload
  Result<Model> back = Open(Seal(m));
  ASSERT_TRUE(back.ok()) << back.status().ToString();
  ExpectSameModel(*back, m);
  EXPECT_TRUE(back->payload.empty());
  EXPECT_TRUE(back->feature_space.empty());
}

TEST(ModelEnvelope, RoundTripOfAOneMegabytePayload) {
  Bytes payload(1 << 20);
  for (size_t i = 0; i < payload.size(); i++) payload[i] = uint8_t((i * 131) ^ (i >> 8));
  const Model m = MakeModel(payload);
  Result<Model> back = Open(Seal(m));
  ASSERT_TRUE(back.ok()) << back.status().ToString();
  EXPECT_EQ(back->payload, payload);
  ExpectSameModel(*back, m);
}

TEST(ModelEnvelope, RoundTripKeepsExtremeVersionsAndNotes) {
  Model m = MakeModel();
  m.version = std::numeric_limits<uint64_t>::max();
  m.provenance.sources = {{"robot-b", "color", std::numeric_limits<uint64_t>::max(), ""}};
  m.provenance.chain_depth = std::numeric_limits<uint32_t>::max();
  m.provenance.notes = {{"", ""}, {"unicode", "gr\xc3\xbcn"}, {"quote", "a \"b\" c"}};
  Result<Model> back = Open(Seal(m));
  ASSERT_TRUE(back.ok()) << back.status().ToString();
  ExpectSameModel(*back, m);
}

TEST(ModelChecksum, StableForEqualInput) {
  EXPECT_EQ(Seal(MakeModel()).checksum, Seal(MakeModel()).checksum);
  const WireModel w = Seal(MakeModel());
  EXPECT_EQ(ComputeChecksum(w), ComputeChecksum(w));
}

TEST(ModelChecksum, ChangesWithEveryField) {
  const WireModel base = Seal(MakeModel());
  const std::vector<std::pair<const char*, std::function<void(WireModel&)>>> changes = {
      {"owner", [](WireModel& w) { w.owner += "x"; }},
      {"learner", [](WireModel& w) { w.learner += "x"; }},
      {"kind", [](WireModel& w) { w.kind += "x"; }},
      {"version", [](WireModel& w) { w.version++; }},
      {"schema", [](WireModel& w) { w.schema++; }},
      {"meta", [](WireModel& w) { w.meta.back() ^= 1; }},
      {"payload", [](WireModel& w) { w.payload.back() ^= 1; }},
      {"payload length", [](WireModel& w) { w.payload.push_back(0); }},
      // Length prefixes keep field boundaries: moving a character from owner to learner must show.
      {"owner/learner boundary", [](WireModel& w) { w.owner = "robot-"; w.learner = "acolor"; }},
      {"meta/payload boundary", [](WireModel& w) { w.payload.insert(w.payload.begin(), w.meta.back()); w.meta.pop_back(); }},
  };
  for (const auto& [what, change] : changes) {
    WireModel w = base;
    change(w);
    EXPECT_NE(ComputeChecksum(w), base.checksum) << what;
  }
  // The checksum does not cover itself.
  WireModel w = base;
  w.checksum = "whatever";
  EXPECT_EQ(ComputeChecksum(w), base.checksum);
}

TEST(ModelOpen, FlippedPayloadByteIsCorrupt) {
  WireModel w = Seal(MakeModel());
  w.payload[0] ^= 0x80;
  EXPECT_TRUE(IsError(Open(w), Code::kCorrupt, "robot-a/color@7: checksum mismatch"));
}

TEST(ModelOpen, TakingThePayloadMovesItOnlyWhenTheModelOpens) {
  WireModel w = Seal(MakeModel());
  const Bytes payload = w.payload;
  Result<Model> m = OpenTakingPayload(w);
  ASSERT_TRUE(m.ok()) << m.status().ToString();
  EXPECT_EQ(m->payload, payload);
  EXPECT_TRUE(w.payload.empty());
  EXPECT_EQ(m->feature_space, Open(Seal(MakeModel()))->feature_space);

  WireModel bad = Seal(MakeModel());
  bad.payload[0] ^= 0x80;
  const Bytes flipped = bad.payload;
  EXPECT_TRUE(IsError(OpenTakingPayload(bad), Code::kCorrupt, "checksum mismatch"));
  EXPECT_EQ(bad.payload, flipped);  // a model that does not open keeps its bytes
}

TEST(ModelOpen, FlippedMetaByteIsCorrupt) {
  WireModel w = Seal(MakeModel());
  w.meta[w.meta.size() / 2] ^= 0x01;
  EXPECT_TRUE(IsError(Open(w), Code::kCorrupt, "checksum"));
}

TEST(ModelOpen, ChangedVersionIsCorrupt) {
  WireModel w = Seal(MakeModel());
  w.version = 8;
  EXPECT_TRUE(IsError(Open(w), Code::kCorrupt, "checksum"));
}

TEST(ModelOpen, WrongChecksumTextIsCorrupt) {
  WireModel w = Seal(MakeModel());
  for (char& c : w.checksum) c = char(std::toupper(static_cast<unsigned char>(c)));  // hex is lowercase
  EXPECT_TRUE(IsError(Open(w), Code::kCorrupt, "checksum"));
}

TEST(ModelOpen, NewerEnvelopeVersionIsUnsupported) {
  Json meta = ValidMetaJson();
  meta["v"] = 99;
  meta["something_new"] = "a field this build does not know";
  EXPECT_TRUE(IsError(Open(ResealedWithMeta(ToCbor(meta))), Code::kUnsupported,
                      "robot-a/color@7: envelope version 99 is newer than this build's 1"));
}

TEST(ModelOpen, CurrentEnvelopeVersionWithExtraFieldsOpens) {
  Json meta = ValidMetaJson();
  meta["later_addition"] = 5;  // same version, unknown extra key: ignored
  Result<Model> m = Open(ResealedWithMeta(ToCbor(meta)));
  ASSERT_TRUE(m.ok()) << m.status().ToString();
  EXPECT_EQ(m->feature_space, (std::vector<std::string>{"r", "g", "b"}));
}

TEST(ModelOpen, UndecodableMetaWithValidChecksumIsCorrupt) {
  for (const Bytes& meta : {Bytes{}, Bytes{0xff}, Bytes{0xa1, 0x61}, Bytes{0x1c, 0x00, 0x00}}) {
    EXPECT_TRUE(IsError(Open(ResealedWithMeta(meta)), Code::kCorrupt, "robot-a/color@7"))
        << "meta of " << meta.size() << " bytes";
  }
}

TEST(ModelOpen, MetaWithMissingOrMistypedFieldsIsCorruptAndNamesTheField) {
  struct Case {
    const char* what;
    std::function<void(Json&)> edit;
    const char* expected;
  };
  const std::vector<Case> cases = {
      {"meta not an object", [](Json& j) { j = Json::array({1, 2}); }, "'v'"},
      {"no version", [](Json& j) { j.erase("v"); }, "'v'"},
      {"fractional version", [](Json& j) { j["v"] = 1.5; }, "'v'"},
      {"no features", [](Json& j) { j.erase("features"); }, "'features'"},
      {"feature not a string", [](Json& j) { j["features"] = {"r", 2}; }, "'features'"},
      {"no provenance", [](Json& j) { j.erase("provenance"); }, "'provenance'"},
      {"sources not an array", [](Json& j) { j["provenance"]["sources"] = 3; }, "sources"},
      {"source without owner", [](Json& j) { j["provenance"]["sources"] = {{{"learner", "x"}}}; }, "'owner'"},
      {"negative depth", [](Json& j) { j["provenance"]["depth"] = -1; }, "depth"},
      {"note not a string", [](Json& j) { j["provenance"]["notes"] = {{"n", 1}}; }, "'n'"},
  };
  for (const auto& c : cases) {
    Json meta = ValidMetaJson();
    c.edit(meta);
    Result<Model> m = Open(ResealedWithMeta(ToCbor(meta)));
    EXPECT_TRUE(IsError(m, Code::kCorrupt, c.expected)) << c.what;
    EXPECT_TRUE(IsError(m, Code::kCorrupt, "robot-a/color@7: meta")) << c.what;
  }
}

TEST(ModelId, IsOwnerSlashLearnerAtVersion) {
  EXPECT_EQ(ModelId("robot-a", "color", 3), "robot-a/color@3");
  EXPECT_EQ(ModelId("r", "l", 0), "r/l@0");
  EXPECT_EQ(ModelId("r", "l", std::numeric_limits<uint64_t>::max()), "r/l@18446744073709551615");
}

}  // namespace
}  // namespace rmx::core
