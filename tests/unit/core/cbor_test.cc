#include "core/cbor.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <vector>

#include "unit/core/test_util.h"

namespace rmx::core {
namespace {

using test::IsError;

double FromBits(uint64_t bits) {
  double d;
  std::memcpy(&d, &bits, sizeof d);
  return d;
}

uint64_t Bits(double d) {
  uint64_t b;
  std::memcpy(&b, &d, sizeof b);
  return b;
}

// Values whose exact bit patterns must survive: NaN payloads and signs are not arithmetic, so only a
// bitwise comparison (not EXPECT_EQ, not a tolerance) says the codec kept them.
const std::vector<uint64_t> kPatterns = {
    0x7ff8000000000000ull,  // quiet NaN
    0xfff8000000000000ull,  // negative quiet NaN
    0x7ff8000000000123ull,  // quiet NaN with a payload
    0x7ff0000000000001ull,  // signalling NaN
    0x7ff0000000000000ull,  // +inf
    0xfff0000000000000ull,  // -inf
    0x8000000000000000ull,  // -0.0
    0x0000000000000001ull,  // smallest subnormal
    0x7fefffffffffffffull,  // largest finite
    0x3ff0000000000000ull,  // 1.0
    0xc00921fb54442d18ull,  // -pi
};

Json RoundTrip(const Json& j) {
  Result<Json> back = FromCbor(ToCbor(j));
  EXPECT_TRUE(back.ok()) << back.status().ToString();
  return back.ok() ? *back : Json();
}

TEST(Cbor, DoublesTravelAsLittleEndianBinary) {
  const double one = 1.0;  // 0x3ff0000000000000
  Json j = BinaryDoubles(&one, 1);
  ASSERT_TRUE(j.is_binary());
  EXPECT_EQ(j.get_binary(), (std::vector<uint8_t>{0, 0, 0, 0, 0, 0, 0xf0, 0x3f}));
}

TEST(Cbor, VectorRoundTripKeepsBitPatterns) {
  Eigen::VectorXd v(long(kPatterns.size()));
  for (size_t i = 0; i < kPatterns.size(); i++) v[long(i)] = FromBits(kPatterns[i]);
  const Json back = RoundTrip({{"v", BinaryVector(v)}});
  Result<Eigen::VectorXd> r = ReadVector(back["v"], "v", long(kPatterns.size()));
  ASSERT_TRUE(r.ok()) << r.status().ToString();
  ASSERT_EQ(r->size(), long(kPatterns.size()));
  for (size_t i = 0; i < kPatterns.size(); i++)
    EXPECT_EQ(Bits((*r)[long(i)]), kPatterns[i]) << "element " << i;
}

TEST(Cbor, EmptyVectorRoundTrips) {
  Result<Eigen::VectorXd> r = ReadVector(RoundTrip(BinaryVector(Eigen::VectorXd())), "v", 0);
  ASSERT_TRUE(r.ok()) << r.status().ToString();
  EXPECT_EQ(r->size(), 0);
}

TEST(Cbor, MatrixRoundTripIsColumnMajorAndBitExact) {
  Eigen::MatrixXd m(2, 3);
  m << 1, 2, 3,
       4, std::numeric_limits<double>::quiet_NaN(), -std::numeric_limits<double>::infinity();
  const Json j = BinaryMatrix(m);
  EXPECT_EQ(j["rows"], 2);
  EXPECT_EQ(j["cols"], 3);
  // Column-major: (0,0) (1,0) (0,1) (1,1) (0,2) (1,2).
  Result<std::vector<double>> flat = ReadDoubles(j["data"], "data");
  ASSERT_TRUE(flat.ok()) << flat.status().ToString();
  ASSERT_EQ(flat->size(), 6u);
  EXPECT_EQ((*flat)[0], 1);
  EXPECT_EQ((*flat)[1], 4);
  EXPECT_EQ((*flat)[2], 2);
  EXPECT_TRUE(std::isnan((*flat)[3]));
  EXPECT_EQ((*flat)[4], 3);
  EXPECT_EQ((*flat)[5], -std::numeric_limits<double>::infinity());

  Result<Eigen::MatrixXd> back = ReadMatrix(RoundTrip(j), "m", 2, 3);
  ASSERT_TRUE(back.ok()) << back.status().ToString();
  ASSERT_EQ(back->rows(), 2);
  ASSERT_EQ(back->cols(), 3);
  for (long r = 0; r < 2; r++)
    for (long c = 0; c < 3; c++) EXPECT_EQ(Bits((*back)(r, c)), Bits(m(r, c))) << r << "," << c;
}

TEST(Cbor, MatrixShapeIsCheckedOnlyWhenAsked) {
  const Json j = RoundTrip(BinaryMatrix(Eigen::MatrixXd::Zero(3, 2)));
  EXPECT_TRUE(ReadMatrix(j, "m").ok());
  EXPECT_TRUE(ReadMatrix(j, "m", 3).ok());
  EXPECT_TRUE(ReadMatrix(j, "m", -1, 2).ok());
  EXPECT_TRUE(IsError(ReadMatrix(j, "weights", 2, 3), Code::kCorrupt, "weights: unexpected shape 3x2"));
  EXPECT_TRUE(IsError(ReadMatrix(j, "weights", 3, 3), Code::kCorrupt, "weights"));
}

TEST(Cbor, WrongSizesAreRejected) {
  const Eigen::VectorXd v = Eigen::VectorXd::Ones(3);
  EXPECT_TRUE(IsError(ReadVector(BinaryVector(v), "means", 4), Code::kCorrupt, "means: expected 4 values, got 3"));

  Json seven_bytes = Json::binary({1, 2, 3, 4, 5, 6, 7});
  EXPECT_TRUE(IsError(ReadDoubles(seven_bytes, "w"), Code::kCorrupt, "w: binary length is not a multiple of 8"));

  Json lying = BinaryMatrix(Eigen::MatrixXd::Zero(2, 2));
  lying["rows"] = 3;  // 3x2 declared, 4 values stored
  EXPECT_TRUE(IsError(ReadMatrix(lying, "cov"), Code::kCorrupt, "cov: data length does not match its shape"));

  Json negative = BinaryMatrix(Eigen::MatrixXd::Zero(0, 0));
  negative["rows"] = -1;
  EXPECT_TRUE(IsError(ReadMatrix(negative, "cov"), Code::kCorrupt, "cov"));
}

TEST(Cbor, AShapeWhoseSizeOverflowsIsRejected) {
  // rows * cols = 2^64 wraps to 0 in 64 bits, which would "match" empty data.
  Json huge = BinaryMatrix(Eigen::MatrixXd());
  huge["rows"] = int64_t(1) << 32;
  huge["cols"] = int64_t(1) << 32;
  EXPECT_TRUE(IsError(ReadMatrix(huge, "cov"), Code::kCorrupt, "cov: data length does not match its shape"));
  huge["rows"] = int64_t(1) << 62;
  huge["cols"] = 4;
  EXPECT_TRUE(IsError(ReadMatrix(huge, "cov"), Code::kCorrupt, "cov"));
  // A zero dimension with a huge other one is an empty matrix only when there is no data.
  Json empty = BinaryMatrix(Eigen::MatrixXd());
  empty["rows"] = int64_t(1) << 40;
  EXPECT_TRUE(ReadMatrix(empty, "m").ok());
}

TEST(Cbor, NonBinaryIsRejected) {
  EXPECT_TRUE(IsError(ReadDoubles(Json::array({1.0, 2.0}), "x"), Code::kCorrupt, "x: expected a binary array"));
  EXPECT_TRUE(IsError(ReadVector(Json("text"), "x"), Code::kCorrupt, "x"));
  EXPECT_TRUE(IsError(ReadMatrix(Json::array(), "m"), Code::kCorrupt, "m: expected a matrix object"));
  EXPECT_TRUE(IsError(ReadMatrix(Json{{"rows", 1}, {"cols", 1}}, "m"), Code::kCorrupt, "'data'"));
}

TEST(Cbor, FromCborOfTruncatedBytesIsCorrupt) {
  const Bytes good = ToCbor({{"name", "color"}, {"w", BinaryVector(Eigen::VectorXd::Ones(4))}});
  ASSERT_TRUE(FromCbor(good).ok());
  for (size_t keep : {size_t(0), size_t(1), good.size() / 2, good.size() - 1}) {
    Bytes cut(good.begin(), good.begin() + long(keep));
    EXPECT_TRUE(IsError(FromCbor(cut), Code::kCorrupt, "CBOR")) << "kept " << keep << " of " << good.size();
  }
}

TEST(Cbor, FromCborOfGarbageIsCorrupt) {
  EXPECT_TRUE(IsError(FromCbor(Bytes{0xff}), Code::kCorrupt, "CBOR"));              // break outside a container
  EXPECT_TRUE(IsError(FromCbor(Bytes{0x1c}), Code::kCorrupt, "CBOR"));              // reserved additional info
  EXPECT_TRUE(IsError(FromCbor(Bytes{0x62, 0x61}), Code::kCorrupt, "CBOR"));        // text shorter than its length
  EXPECT_TRUE(IsError(FromCbor(Bytes{}), Code::kCorrupt, "CBOR"));
  Bytes trailing = ToCbor(Json(1));
  trailing.push_back(0x01);  // one complete item followed by another: not "one item"
  EXPECT_TRUE(IsError(FromCbor(trailing), Code::kCorrupt, "CBOR"));
}

TEST(Cbor, FieldHelpersReturnValues) {
  const Json obj = RoundTrip({{"s", "x"}, {"n", 2.5}, {"i", -3}, {"u", 7u}, {"ss", {"a", "b"}}});
  EXPECT_EQ(*StringField(obj, "s"), "x");
  EXPECT_EQ(*NumberField(obj, "n"), 2.5);
  EXPECT_EQ(*NumberField(obj, "i"), -3.0);  // an integer is a number
  EXPECT_EQ(*IntField(obj, "i"), -3);
  EXPECT_EQ(*IntField(obj, "u"), 7);
  EXPECT_EQ(*StringsField(obj, "ss"), (std::vector<std::string>{"a", "b"}));
  Result<const Json*> f = Field(obj, "s");
  ASSERT_TRUE(f.ok());
  EXPECT_EQ(**f, "x");
}

TEST(Cbor, FieldHelpersNameTheFieldInErrors) {
  const Json obj = {{"s", "x"}, {"n", 2.5}, {"list", {"a", 1}}};
  EXPECT_TRUE(IsError(Field(obj, "absent"), Code::kCorrupt, "missing field 'absent'"));
  EXPECT_TRUE(IsError(Field(Json::array(), "k"), Code::kCorrupt, "'k'"));
  EXPECT_TRUE(IsError(StringField(obj, "n"), Code::kCorrupt, "field 'n' is not a string"));
  EXPECT_TRUE(IsError(StringField(obj, "absent"), Code::kCorrupt, "'absent'"));
  EXPECT_TRUE(IsError(NumberField(obj, "s"), Code::kCorrupt, "field 's' is not a number"));
  EXPECT_TRUE(IsError(IntField(obj, "n"), Code::kCorrupt, "field 'n' is not an integer"));
  EXPECT_TRUE(IsError(StringsField(obj, "s"), Code::kCorrupt, "field 's' is not an array"));
  EXPECT_TRUE(IsError(StringsField(obj, "list"), Code::kCorrupt, "field 'list' holds a non-string"));
}

}  // namespace
}  // namespace rmx::core

namespace rmx::core {
namespace {

// Found by fuzzing: the CBOR reader recursed once per level until the stack overflowed (SIGSEGV at
// ~100 000 levels of one-element arrays in the plain build, a few thousand under ASan).
TEST(FromCbor, RefusesDeepNestingInsteadOfOverflowingTheStack) {
  for (uint8_t open : {uint8_t(0x81), uint8_t(0xa1)}) {  // array of 1; map of 1 (key "", then the value)
    Bytes deep;
    for (int i = 0; i < 200000; i++) {
      if (open == 0xa1) deep.push_back(0xa1), deep.push_back(0x60);
      else deep.push_back(0x81);
    }
    deep.push_back(0x00);
    auto r = FromCbor(deep);
    ASSERT_FALSE(r.ok());
    EXPECT_EQ(r.status().code(), Code::kCorrupt);
    EXPECT_NE(r.status().message().find("deeper than"), std::string::npos) << r.status().message();
  }
  Bytes ok = {0x81, 0x81, 0x81, 0x00};  // [[[0]]]
  ASSERT_TRUE(FromCbor(ok).ok());
  EXPECT_EQ(FromCbor(ok)->dump(), "[[[0]]]");
}

}  // namespace
}  // namespace rmx::core
