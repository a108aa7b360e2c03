// The verb handlers' argument helpers: CBOR objects only, optional strings, rows checked against their
// names and labels, and the JSON forms of a stored model and a mapping.
#include "verb_args.h"

#include <gtest/gtest.h>

#include "unit/core/test_util.h"
#include "unit/daemon/fakes_extra.h"

namespace rmx::daemon {
namespace {

using core::Json;

TEST(VerbArgs, NoBodyIsAnEmptyObjectAndAnObjectDecodes) {
  auto none = Args({});
  ASSERT_TRUE(none.ok());
  EXPECT_TRUE(none->is_object());
  EXPECT_TRUE(none->empty());
  auto some = Args(core::ToCbor({{"learner", "l"}, {"n", 3}}));
  ASSERT_TRUE(some.ok());
  EXPECT_EQ((*some)["learner"], "l");
  EXPECT_EQ((*some)["n"], 3);
}

TEST(VerbArgs, ANonObjectOrGarbageIsInvalidArgument) {
  EXPECT_TRUE(test::IsError(Args(core::ToCbor(Json::array({1, 2}))), Code::kInvalidArgument, "not a CBOR object"));
  EXPECT_TRUE(test::IsError(Args(core::ToCbor("learner")), Code::kInvalidArgument, "not a CBOR object"));
  EXPECT_TRUE(test::IsError(Args(core::Bytes{0xff, 0x00, 0x13}), Code::kInvalidArgument, "not a CBOR object"));
}

TEST(VerbArgs, OptStringIsEmptyWhenAbsentOrNotAString) {
  const Json a = {{"s", "x"}, {"n", 4}, {"b", true}};
  EXPECT_EQ(OptString(a, "s"), "x");
  EXPECT_EQ(OptString(a, "n"), "");
  EXPECT_EQ(OptString(a, "b"), "");
  EXPECT_EQ(OptString(a, "missing"), "");
}

// Issue 22 repro 11: text that is not UTF-8 ends up in replies rmxctl prints as JSON; refused for every verb.
TEST(VerbArgs, TextThatIsNotUtf8IsRefusedWithItsFieldNamed) {
  core::Dataset rows = fake::Rows({"x", "y"}, {{1, 2}, {3, 4}}, {"a", "\xe9t\xe9"});
  EXPECT_TRUE(test::IsError(Args(core::ToCbor(fake::RowsArgs(rows))), Code::kInvalidArgument,
                            "command arguments: labels[1] is not valid UTF-8"));
  EXPECT_TRUE(test::IsError(Args(core::ToCbor({{"learner", "col\xffor"}})), Code::kInvalidArgument,
                            "command arguments: learner is not valid UTF-8"));
  rows.labels = {"a", "b"};
  rows.features = {"x", "\xc0\xaf"};
  EXPECT_TRUE(test::IsError(Args(core::ToCbor(fake::RowsArgs(rows))), Code::kInvalidArgument, "features[1]"));
  rows.features = {"x", "y"};
  rows.context_ids = {"c1", "\xed\xa0\x80"};
  EXPECT_TRUE(test::IsError(Args(core::ToCbor(fake::RowsArgs(rows))), Code::kInvalidArgument, "context_ids[1]"));
  rows.context_ids = {"c1", "gr\xc3\xbcn"};
  EXPECT_TRUE(Args(core::ToCbor(fake::RowsArgs(rows))).ok());
}

// Issue 22 repro 8: a 200 MB label was stored as one instance; limits.csv_field_bytes bounds every client.
TEST(VerbArgs, DatasetArgRefusesALabelContextIdOrNameOverTheFieldLimit) {
  core::Dataset rows = fake::Rows({"x", "y"}, {{1, 2}, {3, 4}}, {"a", "abcdefghi"});
  EXPECT_TRUE(DatasetArg(fake::RowsArgs(rows), 9).ok());
  EXPECT_TRUE(test::IsError(DatasetArg(fake::RowsArgs(rows), 8), Code::kInvalidArgument,
                            "labels[1] is 9 bytes, more than limits.csv_field_bytes (8)"));
  rows.labels = {"a", "b"};
  rows.context_ids = {"c1", "c123456789"};
  EXPECT_TRUE(test::IsError(DatasetArg(fake::RowsArgs(rows), 8), Code::kInvalidArgument, "context_ids[1] is 10 bytes"));
  rows.context_ids.clear();
  rows.features = {"x", "y123456789"};
  EXPECT_TRUE(test::IsError(DatasetArg(fake::RowsArgs(rows), 8), Code::kInvalidArgument, "features[1] is 10 bytes"));
}

TEST(VerbArgs, DatasetArgReadsRowsAndContextIds) {
  core::Dataset rows = fake::Rows({"x", "y"}, {{1, 2}, {3, 4}, {5, 6}}, {"a", "b", ""});
  rows.context_ids = {"c1", "c2", "c3"};
  auto d = DatasetArg(fake::RowsArgs(rows));
  ASSERT_TRUE(d.ok()) << d.status().ToString();
  EXPECT_EQ(d->features, rows.features);
  EXPECT_EQ(d->labels, rows.labels);
  EXPECT_EQ(d->context_ids, rows.context_ids);
  EXPECT_EQ(d->x, rows.x);
  // Without context ids none are made up.
  rows.context_ids.clear();
  auto plain = DatasetArg(fake::RowsArgs(rows));
  ASSERT_TRUE(plain.ok());
  EXPECT_TRUE(plain->context_ids.empty());
}

TEST(VerbArgs, DatasetArgRefusesMissingOrInconsistentFields) {
  const core::Dataset rows = fake::Rows({"x", "y"}, {{1, 2}, {3, 4}}, {"a", "b"});
  for (const char* field : {"features", "x", "labels"}) {
    Json a = fake::RowsArgs(rows);
    a.erase(field);
    EXPECT_FALSE(DatasetArg(a).ok()) << "without " << field;
    EXPECT_TRUE(test::Contains(DatasetArg(a).status().message(), field));
  }
  Json wrong_cols = fake::RowsArgs(rows);
  wrong_cols["features"] = {"x", "y", "z"};  // three names for two columns
  EXPECT_FALSE(DatasetArg(wrong_cols).ok());
  Json wrong_labels = fake::RowsArgs(rows);
  wrong_labels["labels"] = {"a"};  // one label for two rows
  EXPECT_TRUE(test::IsError(DatasetArg(wrong_labels), Code::kInvalidArgument, "labels"));
  Json wrong_ids = fake::RowsArgs(rows);
  wrong_ids["context_ids"] = {"only-one"};
  EXPECT_TRUE(test::IsError(DatasetArg(wrong_ids), Code::kInvalidArgument, "context ids"));
  Json not_strings = fake::RowsArgs(rows);
  not_strings["context_ids"] = 7;
  EXPECT_FALSE(DatasetArg(not_strings).ok());
}

TEST(VerbArgs, ModelRowNamesEveryStoredField) {
  store::StoredModel m;
  m.wire.owner = "r1";
  m.wire.learner = "l";
  m.wire.kind = "toy";
  m.wire.version = 7;
  m.wire.schema = 2;
  m.wire.checksum = "abc";
  m.own = true;
  m.status = "active";
  m.byte_size = 1234;
  m.stored_at_ms = 99;
  const Json j = ModelRow(m);
  EXPECT_EQ(j["owner"], "r1");
  EXPECT_EQ(j["learner"], "l");
  EXPECT_EQ(j["kind"], "toy");
  EXPECT_EQ(j["version"], 7);
  EXPECT_EQ(j["schema"], 2);
  EXPECT_EQ(j["checksum"], "abc");
  EXPECT_EQ(j["own"], true);
  EXPECT_EQ(j["status"], "active");
  EXPECT_EQ(j["bytes"], 1234);
  EXPECT_EQ(j["stored_at_ms"], 99);
}

TEST(VerbArgs, MappingJsonWritesTheEvidenceRowByRow) {
  core::Mapping m;
  m.peer = "r2";
  m.kind = "toy";
  m.version = 3;
  m.pairs = {{"a", "b"}};
  m.scalars = {{"kappa", 0.25}};
  m.samples = 12;
  m.evidence_rows = {"a", "c"};
  m.evidence_cols = {"b", "d", "e"};
  m.evidence.resize(2, 3);
  m.evidence << 1, 2, 3, 4, 5, 6;
  const Json j = MappingJson(m);
  EXPECT_EQ(j["peer"], "r2");
  EXPECT_EQ(j["version"], 3);
  EXPECT_EQ(j["samples"], 12);
  EXPECT_EQ(j["scalars"]["kappa"], 0.25);
  EXPECT_EQ(j["evidence"]["rows"], Json({"a", "c"}));
  EXPECT_EQ(j["evidence"]["cols"], Json({"b", "d", "e"}));
  EXPECT_EQ(j["evidence"]["matrix"], Json({{1, 2, 3}, {4, 5, 6}}));  // row-major, not column-major
}

}  // namespace
}  // namespace rmx::daemon
