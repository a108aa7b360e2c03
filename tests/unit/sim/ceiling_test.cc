#include "sim/ceiling.h"

#include <gtest/gtest.h>

#include "sim/world.h"

namespace rmx::sim {
namespace {

Object Thing(std::string name, std::string colour, std::string texture) {
  return Object{std::move(name), {std::move(colour), std::move(texture), "flat", "small"}, {}, {}};
}

TEST(Ceiling, ObjectsThatShareAllTheirPropertiesAreConfusedAndTheOthersAreNot) {
  auto w = World::FromObjects({Thing("a", "red", "smooth"), Thing("b", "red", "smooth"), Thing("c", "blue", "rough")});
  ASSERT_TRUE(w.ok());
  // a and b show the same colour and texture: the best guess names a (the lower index) for both.
  const Ceiling c = PropertyCombinationCeiling(*w, {Aspect::kColor, Aspect::kTexture});
  EXPECT_NEAR(c.recall, (1 + 0 + 1) / 3.0, 1e-12);
  EXPECT_NEAR(c.precision, (0.5 + 0 + 1) / 3.0, 1e-12);
  // By texture alone a and b are still one combination.
  EXPECT_NEAR(PropertyCombinationCeiling(*w, {Aspect::kTexture}).recall, 2 / 3.0, 1e-12);
}

TEST(Ceiling, SidesOfOtherPropertiesCountByTheirShare) {
  Object a = Thing("a", "red", "smooth"), b = Thing("b", "blue", "smooth");
  // a shows red on one side and blue (like b) on the other.
  a.views = {Object::View{{"red", "smooth", "flat", "small"}, {}}, Object::View{{"blue", "smooth", "flat", "small"}, {}}};
  auto w = World::FromObjects({a, b});
  ASSERT_TRUE(w.ok());
  // "red" names a (half of a's instances); "blue": b has mass 1, a 0.5 -> names b.
  const Ceiling c = PropertyCombinationCeiling(*w, {Aspect::kColor});
  EXPECT_NEAR(c.recall, (0.5 + 1.0) / 2, 1e-12);
  EXPECT_NEAR(c.precision, (1.0 + 1.0 / 1.5) / 2, 1e-12);
}

TEST(Ceiling, TheBayesClassifierTellsApartWhatTheNoiseAllows) {
  auto far = World::FromObjects({Thing("a", "red", "smooth"), Thing("b", "blue", "rough")});
  auto same = World::FromObjects({Thing("a", "red", "smooth"), Thing("b", "red", "smooth")});
  ASSERT_TRUE(far.ok() && same.ok());
  SensorProfile p = *SensorProfile::ByName("hsv-camera");
  p.color_noise = 0.02;
  p.texture_noise = 0.02;
  for (bool identical : {false, true}) {
    const Sensor s(identical ? *same : *far, p, 5);
    std::vector<Reading> readings;
    for (int i = 0; i < 2; i++)
      for (int k = 0; k < 100; k++) readings.push_back(s.Instance(i, k));
    auto best = MostLikelyObjects(s, readings, {"color.hsv", "texture.gabor"});
    ASSERT_TRUE(best.ok()) << best.status().ToString();
    int right = 0;
    for (size_t r = 0; r < readings.size(); r++) right += (*best)[r] == readings[r].object;
    if (identical) EXPECT_EQ(right, 100);  // identical objects: always the first (ties to the lower index)
    else EXPECT_EQ(right, 200);
  }
  const Sensor s(*far, p, 5);
  EXPECT_EQ(MostLikelyObjects(s, {s.Instance(0, 0)}, {"color.rgb"}).status().code(), Code::kInvalidArgument);
}

}  // namespace
}  // namespace rmx::sim
