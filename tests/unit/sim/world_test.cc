#include "sim/world.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <set>

#include "sim/sensor.h"

namespace rmx::sim {
namespace {

Sensor MakeSensor(const std::string& profile, uint64_t world_seed = 42, uint64_t sensor_seed = 7, int objects = 12) {
  return Sensor(World::Make(world_seed, objects), *SensorProfile::ByName(profile), sensor_seed);
}

bool SameData(const core::Dataset& a, const core::Dataset& b) {
  return a.features == b.features && a.labels == b.labels && a.context_ids == b.context_ids &&
         a.x.rows() == b.x.rows() && a.x.cols() == b.x.cols() &&
         (a.x.array() == b.x.array() || (a.x.array().isNaN() && b.x.array().isNaN())).all();
}

TEST(World, SameSeedSameWorldOtherSeedOtherWorld) {
  const World a = World::Make(1, 20), b = World::Make(1, 20), c = World::Make(2, 20);
  ASSERT_EQ(a.size(), 20);
  bool differs = false;
  for (int i = 0; i < a.size(); i++) {
    EXPECT_EQ(a.object(i).name, "obj" + std::to_string(i));
    EXPECT_EQ(a.object(i).properties, b.object(i).properties);
    for (Aspect asp : kAspects) {
      EXPECT_EQ(a.object(i).Truth(asp), b.object(i).Truth(asp));
      differs |= a.object(i).Truth(asp) != c.object(i).Truth(asp);
    }
  }
  EXPECT_TRUE(differs);
}

TEST(World, MakeDealsEveryPropertyEvenly) {
  const World w = World::Make(3, 12);
  for (Aspect a : kAspects)
    for (const auto& p : PropertyNames(a))
      EXPECT_EQ(w.ObjectsWith(a, p).size(), 12 / PropertyNames(a).size()) << AspectName(a) << " " << p;
  // True values stray from the prototype, but not far.
  const Object& o = w.object(0);
  const Eigen::VectorXd proto = *Prototype(Aspect::kColor, o.Property(Aspect::kColor));
  EXPECT_NE(o.Truth(Aspect::kColor), proto);
  EXPECT_LT((o.Truth(Aspect::kColor) - proto).cwiseAbs().maxCoeff(), 5 * World::ObjectSpread(Aspect::kColor));
}

TEST(World, PropertiesHaveThePaperShape) {
  EXPECT_EQ(PropertyNames(Aspect::kColor),
            (std::vector<std::string>{"red", "green", "blue", "yellow", "orange", "purple"}));
  EXPECT_EQ(PropertyNames(Aspect::kTexture), (std::vector<std::string>{"smooth", "striped", "dotted", "rough"}));
  EXPECT_EQ(PropertyNames(Aspect::kShape), (std::vector<std::string>{"flat", "round"}));
  EXPECT_EQ(PropertyNames(Aspect::kSize), (std::vector<std::string>{"small", "large"}));
  EXPECT_EQ(Prototype(Aspect::kColor, "teal").status().code(), Code::kNotFound);
}

TEST(World, FromObjectsFillsPrototypesAndRefusesBadObjects) {
  Object mug{"mug", {"red", "smooth", "round", "small"}, {}, {}};
  auto w = World::FromObjects({mug});
  ASSERT_TRUE(w.ok()) << w.status().ToString();
  EXPECT_EQ(w->object(0).Truth(Aspect::kColor), *Prototype(Aspect::kColor, "red"));
  EXPECT_EQ(w->object(0).Truth(Aspect::kSize), *Prototype(Aspect::kSize, "small"));

  Object teal = mug;
  teal.properties[size_t(Aspect::kColor)] = "teal";
  EXPECT_EQ(World::FromObjects({teal}).status().code(), Code::kInvalidArgument);
  EXPECT_EQ(World::FromObjects({mug, mug}).status().code(), Code::kInvalidArgument);
  Object bad_truth = mug;
  bad_truth.truth[size_t(Aspect::kShape)] = Eigen::Vector2d(1, 2);
  EXPECT_EQ(World::FromObjects({bad_truth}).status().code(), Code::kInvalidArgument);
}

TEST(Sensor, DomainsAndTheirDimensions) {
  EXPECT_EQ(*DomainDims("color.rgb"), (std::vector<std::string>{"r", "g", "b"}));
  EXPECT_EQ(*DomainDims("color.hsv"), (std::vector<std::string>{"h", "s", "v"}));
  EXPECT_EQ(*DomainDims("texture.gabor"), (std::vector<std::string>{"mean", "std"}));
  EXPECT_EQ(*DomainDims("shape.curvature"), (std::vector<std::string>{"curvature"}));
  EXPECT_EQ(*DomainDims("size.extent"), (std::vector<std::string>{"width", "height"}));
  EXPECT_EQ(DomainDims("terrain.elevation8x8"), nullptr);
  EXPECT_EQ(Domains().size(), 5u);
}

TEST(Sensor, ProfilesByName) {
  for (const auto& name : SensorProfile::BuiltinNames()) {
    auto p = SensorProfile::ByName(name);
    ASSERT_TRUE(p.ok()) << name;
    EXPECT_TRUE(p->Validate().ok()) << name;
    EXPECT_EQ(p->has_laser, name.find("+laser") != std::string::npos);
  }
  EXPECT_EQ(SensorProfile::BuiltinNames().size(), 6u);
  EXPECT_EQ(SensorProfile::ByName("hsv-camera")->SensedDomains(),
            (std::vector<std::string>{"color.hsv", "texture.gabor"}));
  EXPECT_EQ(SensorProfile::ByName("warm-camera+laser")->SensedDomains(),
            (std::vector<std::string>{"color.rgb", "texture.gabor", "shape.curvature", "size.extent"}));
  auto unknown = SensorProfile::ByName("thermal-camera");
  EXPECT_EQ(unknown.status().code(), Code::kNotFound);
  EXPECT_NE(unknown.status().message().find("rgb-camera"), std::string::npos) << unknown.status().message();

  SensorProfile bad = *SensorProfile::ByName("rgb-camera");
  bad.laser_missing_rate = 1;
  EXPECT_EQ(bad.Validate().code(), Code::kInvalidArgument);
  bad = *SensorProfile::ByName("rgb-camera");
  bad.color_space = "lab";
  EXPECT_EQ(bad.Validate().code(), Code::kInvalidArgument);
}

TEST(Sensor, SameSeedSameDataOtherSeedOtherData) {
  const Sensor a = MakeSensor("rgb-camera+laser"), b = MakeSensor("rgb-camera+laser");
  const Sensor c = MakeSensor("rgb-camera+laser", 42, 8);
  for (const std::string domain : {"color.rgb", "size.extent"}) {
    EXPECT_TRUE(SameData(*a.PropertyTrainingSet(domain, 10), *b.PropertyTrainingSet(domain, 10))) << domain;
    EXPECT_TRUE(SameData(*a.ObjectInstances(domain, 5), *b.ObjectInstances(domain, 5))) << domain;
    EXPECT_FALSE(SameData(*a.ObjectInstances(domain, 5), *c.ObjectInstances(domain, 5))) << domain;
  }
  // Training draws come from their own stream, not the instances robots share.
  EXPECT_NE(a.PropertyTrainingSet("color.rgb", 1)->x.row(0),
            a.Instance(a.world().ObjectsWith(Aspect::kColor, "red")[0], 0).values.at("color.rgb").transpose());
}

TEST(Sensor, ObserveCountsInstancesAndSharesContextIdsAcrossRobots) {
  Sensor a = MakeSensor("rgb-camera"), b = MakeSensor("hsv-camera+laser", 42, 99);
  const Reading first = a.Observe(3), second = a.Observe(3);
  EXPECT_EQ(first.context_id, "obj3#0");
  EXPECT_EQ(second.context_id, "obj3#1");
  EXPECT_EQ(first.values.at("color.rgb"), a.Instance(3, 0).values.at("color.rgb"));
  EXPECT_NE(first.values.at("color.rgb"), second.values.at("color.rgb"));
  EXPECT_EQ(b.Observe(3).context_id, first.context_id);
  // Laser domains are absent entirely without a laser.
  EXPECT_EQ(first.values.count("size.extent"), 0u);
  EXPECT_EQ(first.values.count("color.hsv"), 0u);
  EXPECT_EQ(b.Instance(3, 0).values.count("size.extent"), 1u);
}

TEST(Sensor, PropertyTrainingSetIsLabelledByPropertyWithoutMissingRows) {
  const Sensor s = MakeSensor("rgb-camera+laser");
  auto colour = s.PropertyTrainingSet("color.rgb", 20);
  ASSERT_TRUE(colour.ok()) << colour.status().ToString();
  EXPECT_TRUE(colour->Validate().ok());
  EXPECT_EQ(colour->features, (std::vector<std::string>{"r", "g", "b"}));
  EXPECT_EQ(colour->size(), 6 * 20);
  EXPECT_EQ(colour->Classes(), PropertyNames(Aspect::kColor));
  for (const auto& p : PropertyNames(Aspect::kColor))
    EXPECT_EQ(std::count(colour->labels.begin(), colour->labels.end(), p), 20) << p;
  EXPECT_TRUE((colour->x.array() >= 0 && colour->x.array() <= 1).all());

  auto size = s.PropertyTrainingSet("size.extent", 50);
  ASSERT_TRUE(size.ok());
  EXPECT_EQ(size->size(), 2 * 50);
  EXPECT_TRUE(size->x.allFinite());
}

TEST(Sensor, DatasetsRefuseDomainsTheSensorLacks) {
  const Sensor s = MakeSensor("rgb-camera");
  EXPECT_EQ(s.PropertyTrainingSet("size.extent", 5).status().code(), Code::kNotFound);
  EXPECT_EQ(s.PropertyTrainingSet("color.hsv", 5).status().code(), Code::kNotFound);
  EXPECT_EQ(s.ObjectInstances("shape.curvature", 5).status().code(), Code::kNotFound);
  EXPECT_EQ(s.PropertyTrainingSet("color.lab", 5).status().code(), Code::kInvalidArgument);
  EXPECT_EQ(s.PropertyTrainingSet("color.rgb", 0).status().code(), Code::kInvalidArgument);
}

TEST(Sensor, ObjectInstancesAreLabelledByObjectWithSharedContextIds) {
  const Sensor s = MakeSensor("warm-camera");
  auto d = s.ObjectInstances("texture.gabor", 4);
  ASSERT_TRUE(d.ok());
  EXPECT_TRUE(d->Validate().ok());
  EXPECT_EQ(d->size(), 12 * 4);
  EXPECT_EQ(d->labels[5], "obj1");
  EXPECT_EQ(d->context_ids[5], "obj1#1");
}

TEST(Sensor, LaserMissingRateIsHonoured) {
  const Sensor s = MakeSensor("rgb-camera+laser", 42, 7, 10);
  auto d = s.ObjectInstances("size.extent", 200);
  ASSERT_TRUE(d.ok());
  long missing = 0;
  for (long i = 0; i < d->size(); i++) {
    const bool nan = d->x.row(i).array().isNaN().any();
    EXPECT_EQ(nan, d->x.row(i).array().isNaN().all());  // a miss loses the whole reading
    missing += nan;
  }
  // 2000 Bernoulli(0.1) draws: sd ≈ 0.0067, so ±0.02 is three sd.
  EXPECT_NEAR(double(missing) / double(d->size()), 0.10, 0.02);
}

TEST(Sensor, HsvCameraGivesHsvInTheUnitCubeWithRedWrappingAroundZero) {
  const Sensor s = MakeSensor("hsv-camera");
  auto d = s.ObjectInstances("color.hsv", 50);
  ASSERT_TRUE(d.ok());
  EXPECT_TRUE((d->x.array() >= 0 && d->x.array() <= 1).all());
  // Red's hue straddles the wrap: some instances just above 0, some just below 1.
  long low = 0, high = 0;
  for (int i : s.world().ObjectsWith(Aspect::kColor, "red"))
    for (int k = 0; k < 50; k++) {
      const double h = s.Instance(i, k).values.at("color.hsv")[0];
      low += h < 0.1;
      high += h > 0.9;
    }
  EXPECT_GT(low, 10);
  EXPECT_GT(high, 10);
}

TEST(Sensor, WarmCameraSeesColoursShifted) {
  const Sensor rgb = MakeSensor("rgb-camera"), warm = MakeSensor("warm-camera");
  const Eigen::VectorXd a = rgb.ObjectInstances("color.rgb", 50)->x.colwise().mean();
  const Eigen::VectorXd b = warm.ObjectInstances("color.rgb", 50)->x.colwise().mean();
  EXPECT_GT(b[0] - a[0], 0.03);   // redder
  EXPECT_LT(b[2] - a[2], -0.03);  // less blue
}

// Sanity check of the colour numbers: a nearest-mean classifier, trained on the property training
// set and tested on the (independent) object instances, is well above chance (1/6) but, because
// orange overlaps red and yellow, not perfect.
TEST(Sensor, ColoursAreSeparableButOverlap) {
  const Sensor s = MakeSensor("rgb-camera", 42, 7, 24);
  const core::Dataset train = *s.PropertyTrainingSet("color.rgb", 60);
  const std::vector<std::string>& colours = PropertyNames(Aspect::kColor);
  Eigen::MatrixXd means = Eigen::MatrixXd::Zero(long(colours.size()), 3);
  for (long i = 0; i < train.size(); i++)
    means.row(std::find(colours.begin(), colours.end(), train.labels[size_t(i)]) - colours.begin()) +=
        train.x.row(i) / 60.0;
  const core::Dataset test = *s.ObjectInstances("color.rgb", 30);
  long right = 0;
  for (long i = 0; i < test.size(); i++) {
    Eigen::Index best;
    (means.rowwise() - test.x.row(i)).rowwise().squaredNorm().minCoeff(&best);
    right += colours[size_t(best)] == s.world().object(int(i / 30)).Property(Aspect::kColor);
  }
  const double accuracy = double(right) / double(test.size());
  EXPECT_GT(accuracy, 0.7);
  EXPECT_LT(accuracy, 0.99);
}

}  // namespace
}  // namespace rmx::sim

namespace rmx::sim {
namespace {

TEST(WorldOptions, DefaultsGiveTheOriginalWorld) {
  const World a = World::Make(9, 30), b = World::Make(9, 30, WorldOptions{});
  for (int i = 0; i < a.size(); i++)
    for (Aspect asp : kAspects) {
      EXPECT_EQ(a.object(i).Property(asp), b.object(i).Property(asp));
      EXPECT_EQ(a.object(i).Truth(asp), b.object(i).Truth(asp));
    }
  EXPECT_EQ(a.object(0).ViewCount(), 1);
  WorldOptions bad;
  bad.spread_scale = -1;
  EXPECT_FALSE(bad.Validate().ok());
  bad = WorldOptions();
  bad.views = 0;
  EXPECT_FALSE(bad.Validate().ok());
  bad = WorldOptions();
  bad.view_change = 1.5;
  EXPECT_FALSE(bad.Validate().ok());
}

TEST(WorldOptions, DistinctPairsRepeatAColourAndTextureOnlyOnceAllAreTaken) {
  WorldOptions o;
  o.layout = WorldOptions::Layout::kDistinctPairs;
  for (uint64_t seed = 1; seed <= 20; seed++) {
    const World w = World::Make(seed, 34, o);
    std::map<std::pair<std::string, std::string>, int> pairs;
    for (const auto& obj : w.objects()) pairs[{obj.Property(Aspect::kColor), obj.Property(Aspect::kTexture)}]++;
    int repeats = 0;
    for (const auto& [p, n] : pairs) {
      EXPECT_LE(n, 2);
      repeats += n - 1;
    }
    EXPECT_EQ(repeats, 34 - 24) << "seed " << seed;  // 24 pairs exist; 10 objects must share one
    for (const auto& c : PropertyNames(Aspect::kColor)) EXPECT_GE(w.ObjectsWith(Aspect::kColor, c).size(), 5u);
  }
}

TEST(WorldOptions, SidesShowOtherPropertiesAtTheirRateAndTwoSensorsSeeTheSameSide) {
  WorldOptions o;
  o.views = 3;
  o.view_scale = 0.5;
  o.view_change = 0.5;
  o.spread_scale = 2;
  const World w = World::Make(4, 200, o);
  int changed = 0, later = 0;
  for (const auto& obj : w.objects()) {
    ASSERT_EQ(obj.ViewCount(), 3);
    EXPECT_EQ(obj.ViewProperty(Aspect::kColor, 0), obj.Property(Aspect::kColor));  // the first side is the object's
    for (int v = 1; v < 3; v++, later++) changed += obj.ViewProperty(Aspect::kColor, v) != obj.Property(Aspect::kColor);
    for (int v = 0; v < 3; v++)
      EXPECT_TRUE((obj.Seen(Aspect::kColor, v).array() >= 0).all() && (obj.Seen(Aspect::kColor, v).array() <= 1).all());
  }
  EXPECT_NEAR(double(changed) / later, 0.5, 0.06);
  const Sensor a(w, *SensorProfile::ByName("rgb-camera"), 1), b(w, *SensorProfile::ByName("hsv-camera"), 2);
  std::set<int> seen;
  for (long k = 0; k < 30; k++) {
    EXPECT_EQ(a.Instance(7, k).view, b.Instance(7, k).view);
    seen.insert(a.Instance(7, k).view);
  }
  EXPECT_EQ(seen.size(), 3u);
  // A property is trained from the sides that show it, whatever object they belong to.
  auto train = a.PropertyTrainingSet("color.rgb", 60);
  ASSERT_TRUE(train.ok());
  for (long i = 0; i < train->size(); i++) {
    const Eigen::VectorXd proto = *Prototype(Aspect::kColor, train->labels[size_t(i)]);
    EXPECT_LT((train->x.row(i).transpose() - proto).norm(), 0.75) << train->labels[size_t(i)];
  }
}

}  // namespace
}  // namespace rmx::sim
