#include "sim/terrain.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <set>

namespace rmx::sim {
namespace {

constexpr double kDeg = 180.0 / 3.14159265358979323846;

CaveTerrain Make(uint64_t seed, int segments = 120) {
  CaveOptions o;
  o.segments_per_area = segments;
  auto t = CaveTerrain::Make(seed, o);
  EXPECT_TRUE(t.ok()) << t.status().ToString();
  return std::move(t).value();
}

double Mean(const std::vector<TerrainSegment>& segs, double (*f)(const TerrainSegment&)) {
  double s = 0;
  for (const auto& x : segs) s += f(x);
  return s / double(segs.size());
}

TEST(Terrain, SameSeedSameTerrainOtherSeedOther) {
  const CaveTerrain a = Make(5), b = Make(5), c = Make(6);
  for (CaveArea area : kCaveAreas) {
    ASSERT_EQ(a.Segments(area).size(), 120u);
    for (size_t i = 0; i < a.Segments(area).size(); i++) {
      EXPECT_EQ(a.Segments(area)[i].elevation, b.Segments(area)[i].elevation);
      EXPECT_EQ(a.Segments(area)[i].tilt_cost, b.Segments(area)[i].tilt_cost);
      EXPECT_EQ(a.Segments(area)[i].slowdown_cost, b.Segments(area)[i].slowdown_cost);
    }
    EXPECT_NE(a.Segments(area)[0].elevation, c.Segments(area)[0].elevation);
  }
}

TEST(Terrain, SegmentsHaveSharedIdsAndEightByEightCells) {
  const CaveTerrain t = Make(1, 10);
  std::set<std::string> ids;
  for (CaveArea area : kCaveAreas)
    for (const auto& s : t.Segments(area)) {
      EXPECT_EQ(s.id, std::string(CaveAreaName(area)) + "/" + std::to_string(s.index));
      EXPECT_EQ(s.area, area);
      EXPECT_EQ(s.elevation.size(), kTerrainSegmentCells);
      EXPECT_TRUE(s.elevation.allFinite());
      ids.insert(s.id);
    }
  EXPECT_EQ(ids.size(), 30u);
  EXPECT_EQ(ElevationFeatureNames().size(), 64u);
  EXPECT_EQ(ElevationFeatureNames().front(), "e0");
  EXPECT_EQ(ElevationFeatureNames().back(), "e63");
}

TEST(Terrain, ConsecutiveSegmentsOverlapByTheStride) {
  const CaveTerrain t = Make(2, 10);
  const auto& hall = t.Segments(CaveArea::kHall);
  // Segment i+1 starts 4 columns after segment i: its columns 0..3 are i's columns 4..7.
  for (int r = 0; r < 8; r++)
    for (int c = 0; c < 4; c++) EXPECT_EQ(hall[1].elevation[r * 8 + c], hall[0].elevation[r * 8 + c + 4]);
}

TEST(Terrain, AreasDifferInRoughnessAndCost) {
  const CaveTerrain t = Make(3, 200);
  const auto rough = [](const TerrainSegment& s) { return s.roughness_m; };
  const auto tilt = [](const TerrainSegment& s) { return s.tilt_cost; };
  const double hall = Mean(t.Segments(CaveArea::kHall), rough), room = Mean(t.Segments(CaveArea::kRoom), rough),
               chiffon = Mean(t.Segments(CaveArea::kChiffon), rough);
  EXPECT_GT(room, 3 * hall);     // rocks
  EXPECT_GT(room, 2 * chiffon);
  EXPECT_GT(chiffon, hall);      // ripples
  EXPECT_GT(Mean(t.Segments(CaveArea::kRoom), tilt), 1.5 * Mean(t.Segments(CaveArea::kHall), tilt));
}

TEST(Terrain, StudentCostIsTheAngleFromLevel) {
  const CaveTerrain t = Make(4, 50);
  for (CaveArea area : kCaveAreas)
    for (const auto& s : t.Segments(area)) {
      const double angle = std::acos(std::cos(s.pitch_deg / kDeg) * std::cos(s.roll_deg / kDeg)) * kDeg;
      // Measured with 0.2° IMU noise (clamped at 0): 5 sd.
      EXPECT_NEAR(s.tilt_cost, angle, 1.0) << s.id;
      EXPECT_GE(s.tilt_cost, 0);
      EXPECT_NEAR(SegmentCost(s, CostPolicy::kTilt), s.tilt_cost, 0);
    }
}

TEST(Terrain, TeacherCostIsTheMedianSlowdownOfConsecutiveSegments) {
  const CaveTerrain t = Make(5, 30);
  for (CaveArea area : kCaveAreas) {
    const auto& segs = t.Segments(area);
    for (size_t i = 0; i < segs.size(); i++) {
      // Eq. (4) with n = 3: the median of c_s over i-1, i, i+1; the mean of the two at the ends.
      std::vector<double> w;
      for (size_t k = (i == 0 ? 0 : i - 1); k <= std::min(segs.size() - 1, i + 1); k++) w.push_back(segs[k].slowdown);
      std::sort(w.begin(), w.end());
      const double median = w.size() == 3 ? w[1] : 0.5 * (w[0] + w[1]);
      EXPECT_DOUBLE_EQ(segs[i].slowdown_cost, kTeacherCostScale * median) << segs[i].id;
      EXPECT_EQ(SegmentCost(segs[i], CostPolicy::kSlowdown), segs[i].slowdown_cost);
      EXPECT_GT(segs[i].slowdown, 0.9);  // 2 % timing noise around >= 1
    }
  }
}

TEST(Terrain, PoliciesAreRelatedByAnOffsetOnPackedGround) {
  // Ten times the slowdown runs parallel to the tilt: κ = mean(c^S - c^T) ≈ -10 on Hall and Room,
  // and sand (which slows the teacher more than it tilts the student) shifts it in Chiffon.
  const CaveTerrain t = Make(6, 300);
  const auto diff = [](const TerrainSegment& s) { return s.tilt_cost - s.slowdown_cost; };
  EXPECT_NEAR(Mean(t.Segments(CaveArea::kHall), diff), -10, 0.5);
  EXPECT_NEAR(Mean(t.Segments(CaveArea::kRoom), diff), -10, 1.0);
  EXPECT_LT(Mean(t.Segments(CaveArea::kChiffon), diff), Mean(t.Segments(CaveArea::kHall), diff) - 0.5);
}

TEST(Terrain, ADivergentTeacherMeasuresWhatSlowsAWalkerNotAnOffsetOfTheTilt) {
  CaveOptions exact, walker;
  exact.segments_per_area = walker.segments_per_area = 300;
  walker.policy_divergence = 1;
  const CaveTerrain a = *CaveTerrain::Make(6, exact), b = *CaveTerrain::Make(6, walker);
  // The terrain and the student's cost are the same; only the teacher's cost changes.
  for (CaveArea area : kCaveAreas)
    for (size_t i = 0; i < a.Segments(area).size(); i++) {
      ASSERT_EQ(a.Segments(area)[i].elevation, b.Segments(area)[i].elevation);
      ASSERT_EQ(a.Segments(area)[i].tilt_cost, b.Segments(area)[i].tilt_cost);
    }
  const auto diff = [](const TerrainSegment& s) { return s.tilt_cost - s.slowdown_cost; };
  // No constant offset holds any more: the offset on rocky Room is not Hall's, and per segment it
  // spreads far more than with the exact policy.
  const double hall = Mean(b.Segments(CaveArea::kHall), diff), room = Mean(b.Segments(CaveArea::kRoom), diff);
  EXPECT_GT(std::fabs(room - hall), 1.0) << hall << " " << room;
  auto spread = [&](const CaveTerrain& t) {
    const auto& segs = t.Segments(CaveArea::kRoom);
    const double m = Mean(segs, diff);
    double ss = 0;
    for (const auto& s : segs) ss += (diff(s) - m) * (diff(s) - m);
    return std::sqrt(ss / double(segs.size()));
  };
  EXPECT_GT(spread(b), 1.4 * spread(a));  // the exact policy spreads too: median window, timing noise
  // The slowdown follows the walker's terms: uphill costs more than the same slope downhill.
  EXPECT_GT(kUphillFactor, kDownhillFactor);
  CaveOptions bad;
  bad.policy_divergence = 1.5;
  EXPECT_FALSE(CaveTerrain::Make(1, bad).ok());
}

TEST(Terrain, EachRobotSeesTheSegmentWithItsOwnNoise) {
  const CaveTerrain t = Make(7, 5);
  const TerrainSegment& s = t.Segments(CaveArea::kRoom)[2];
  const Eigen::VectorXd a1 = t.Observe(s, 1), a2 = t.Observe(s, 1), b = t.Observe(s, 2);
  EXPECT_EQ(a1, a2);
  EXPECT_NE(a1, b);
  const double sd = std::sqrt((a1 - s.elevation).squaredNorm() / 64);
  EXPECT_GT(sd, 0.001);  // 2 mm sensor noise, estimated from 64 cells
  EXPECT_LT(sd, 0.004);
}

TEST(Terrain, LabelledDatasetCarriesCostsAsExactDecimals) {
  const CaveTerrain t = Make(8, 20);
  const auto& segs = t.Segments(CaveArea::kChiffon);
  const core::Dataset d = t.Labelled(segs, CostPolicy::kSlowdown, 3);
  ASSERT_TRUE(d.Validate().ok());
  EXPECT_EQ(d.features, ElevationFeatureNames());
  ASSERT_EQ(d.size(), 20);
  for (long i = 0; i < d.size(); i++) {
    double v;
    const std::string& label = d.labels[size_t(i)];
    ASSERT_EQ(std::from_chars(label.data(), label.data() + label.size(), v).ec, std::errc());
    EXPECT_EQ(v, segs[size_t(i)].slowdown_cost);  // shortest round-trip form: bit-exact
    EXPECT_EQ(d.context_ids[size_t(i)], segs[size_t(i)].id);
    EXPECT_EQ(Eigen::VectorXd(d.x.row(i).transpose()), t.Observe(segs[size_t(i)], 3));
  }
}

TEST(Terrain, MakeRefusesBadOptions) {
  const auto bad = [](auto edit) {
    CaveOptions o;
    edit(o);
    return CaveTerrain::Make(1, o).status().code();
  };
  EXPECT_EQ(bad([](CaveOptions& o) { o.segments_per_area = 0; }), Code::kInvalidArgument);
  EXPECT_EQ(bad([](CaveOptions& o) { o.median_window = 0; }), Code::kInvalidArgument);
  EXPECT_EQ(bad([](CaveOptions& o) { o.stride_cells = 9; }), Code::kInvalidArgument);
  EXPECT_EQ(bad([](CaveOptions& o) { o.cell_m = 0; }), Code::kInvalidArgument);
  EXPECT_EQ(bad([](CaveOptions& o) { o.cell_m = NAN; }), Code::kInvalidArgument);
  EXPECT_EQ(bad([](CaveOptions& o) { o.sensor_noise_m = -1; }), Code::kInvalidArgument);
}

}  // namespace
}  // namespace rmx::sim
