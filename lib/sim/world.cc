#include "sim/world.h"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <random>

namespace rmx::sim {
namespace {

struct AspectTable {
  const char* name;
  std::vector<std::string> properties;
  std::vector<std::vector<double>> prototypes;  // parallel to properties
  double spread;
  double lo, hi;  // physical range of the true values
};

// The one place that knows each aspect's numbers (documented in world.h).
const AspectTable& Table(Aspect a) {
  // clang-format off
  static const std::array<AspectTable, kAspectCount> tables = {{
      {"color",
       {"red", "green", "blue", "yellow", "orange", "purple"},
       {{.80, .15, .15}, {.20, .65, .25}, {.15, .25, .80}, {.90, .82, .20}, {.90, .48, .15}, {.50, .20, .65}},
       .05, 0, 1},
      {"texture",
       {"smooth", "striped", "dotted", "rough"},
       {{.10, .05}, {.60, .35}, {.40, .20}, {.30, .45}},
       .03, 0, INFINITY},
      {"shape", {"flat", "round"}, {{.10}, {.45}}, .04, 0, INFINITY},
      {"size", {"small", "large"}, {{.30, .35}, {.70, .80}}, .05, 0, INFINITY},
  }};
  // clang-format on
  return tables[size_t(a)];
}

Eigen::VectorXd ToVector(const std::vector<double>& v) {
  return Eigen::Map<const Eigen::VectorXd>(v.data(), long(v.size()));
}

}  // namespace

const char* AspectName(Aspect a) { return Table(a).name; }

const std::vector<std::string>& PropertyNames(Aspect a) { return Table(a).properties; }

Result<Eigen::VectorXd> Prototype(Aspect a, const std::string& property) {
  const AspectTable& t = Table(a);
  for (size_t i = 0; i < t.properties.size(); i++)
    if (t.properties[i] == property) return ToVector(t.prototypes[i]);
  std::string known;
  for (const auto& p : t.properties) known += (known.empty() ? "" : ", ") + p;
  return Status::NotFound("'" + property + "' is not a " + t.name + " property (known: " + known + ")");
}

double World::ObjectSpread(Aspect a) { return Table(a).spread; }

Status WorldOptions::Validate() const {
  if (!std::isfinite(spread_scale) || spread_scale < 0 || !std::isfinite(view_scale) || view_scale < 0)
    return Status::InvalidArgument("world spread and view scales must be finite and >= 0");
  if (views < 1 || views > 64) return Status::InvalidArgument("a world's objects have 1 to 64 views");
  if (!(view_change >= 0 && view_change <= 1)) return Status::InvalidArgument("view change must be in [0, 1]");
  return Status::Ok();
}

namespace {

// Property indices of `aspect` for n objects, each property as often as the others (± 1).
std::vector<size_t> DealEvenly(Aspect aspect, size_t n, std::mt19937_64& rng) {
  std::vector<size_t> deal(n);
  for (size_t i = 0; i < n; i++) deal[i] = i % Table(aspect).properties.size();
  std::shuffle(deal.begin(), deal.end(), rng);
  return deal;
}

// Textures for objects of the given colours: the objects of each colour take the textures in turn
// from a random start, so a colour + texture pair repeats only once every texture is taken.
std::vector<size_t> DealTexturesPerColour(const std::vector<size_t>& colour, std::mt19937_64& rng) {
  const size_t textures = Table(Aspect::kTexture).properties.size();
  std::vector<size_t> deal(colour.size()), next(Table(Aspect::kColor).properties.size());
  for (auto& s : next) s = std::uniform_int_distribution<size_t>(0, textures - 1)(rng);
  for (size_t i = 0; i < colour.size(); i++) deal[i] = next[colour[i]]++ % textures;
  return deal;
}

// The sides of o (see WorldOptions): each starts from the object's own property and truth or, for
// colour and texture with probability view_change on a side after the first, from another property
// drawn around its prototype; then an offset of sd spread × view_scale, kept in the physical range.
void MakeViews(Object& o, const WorldOptions& options, std::mt19937_64& rng) {
  std::uniform_real_distribution<double> uni(0.0, 1.0);
  o.views.resize(size_t(options.views));
  for (size_t v = 0; v < o.views.size(); v++) {
    Object::View& view = o.views[v];
    for (Aspect a : kAspects) {
      const AspectTable& t = Table(a);
      const bool camera = a == Aspect::kColor || a == Aspect::kTexture;
      const size_t own = size_t(std::find(t.properties.begin(), t.properties.end(), o.Property(a)) - t.properties.begin());
      size_t shown = own;
      Eigen::VectorXd x = o.Truth(a);
      if (v > 0 && camera && uni(rng) < options.view_change) {
        shown = (own + 1 + size_t(uni(rng) * double(t.properties.size() - 1))) % t.properties.size();
        std::normal_distribution<double> spread(0.0, t.spread * options.spread_scale);
        x = ToVector(t.prototypes[shown]);
        for (long d = 0; d < x.size(); d++) x[d] += spread(rng);
      }
      std::normal_distribution<double> offset(0.0, t.spread * options.view_scale);
      for (long d = 0; d < x.size(); d++) x[d] = std::clamp(x[d] + offset(rng), t.lo, t.hi);
      view.properties[size_t(a)] = t.properties[shown];
      view.truth[size_t(a)] = std::move(x);
    }
  }
}

}  // namespace

World World::Make(uint64_t seed, int n_objects) { return Make(seed, n_objects, WorldOptions{}); }

World World::Make(uint64_t seed, int n_objects, const WorldOptions& options) {
  assert(options.Validate().ok());
  std::mt19937_64 rng(seed);
  const size_t n = size_t(std::max(n_objects, 0));
  std::vector<Object> objects(n);
  for (size_t i = 0; i < n; i++) objects[i].name = "obj" + std::to_string(i);
  std::vector<size_t> colour;
  for (Aspect a : kAspects) {
    const AspectTable& t = Table(a);
    const bool per_colour = a == Aspect::kTexture && options.layout == WorldOptions::Layout::kDistinctPairs;
    const std::vector<size_t> deal = per_colour ? DealTexturesPerColour(colour, rng) : DealEvenly(a, n, rng);
    if (a == Aspect::kColor) colour = deal;
    std::normal_distribution<double> spread(0.0, t.spread * options.spread_scale);
    for (size_t i = 0; i < n; i++) {
      Eigen::VectorXd v = ToVector(t.prototypes[deal[i]]);
      for (long d = 0; d < v.size(); d++) v[d] = std::clamp(v[d] + spread(rng), t.lo, t.hi);
      objects[i].properties[size_t(a)] = t.properties[deal[i]];
      objects[i].truth[size_t(a)] = std::move(v);
    }
  }
  if (options.views > 1) {
    std::mt19937_64 view_rng(seed ^ 0x5ee5u);  // its own stream: the truths above do not depend on views
    for (auto& o : objects) MakeViews(o, options, view_rng);
  }
  return World(std::move(objects), seed);
}

Result<World> World::FromObjects(std::vector<Object> objects) {
  for (size_t i = 0; i < objects.size(); i++) {
    Object& o = objects[i];
    if (o.name.empty()) return Status::InvalidArgument("object " + std::to_string(i) + " has no name");
    for (size_t j = 0; j < i; j++)
      if (objects[j].name == o.name) return Status::InvalidArgument("object name '" + o.name + "' appears twice");
    for (Aspect a : kAspects) {
      auto proto = Prototype(a, o.Property(a));
      if (!proto.ok()) return Status::InvalidArgument("object '" + o.name + "': " + proto.status().message());
      Eigen::VectorXd& truth = o.truth[size_t(a)];
      if (truth.size() == 0) truth = *proto;
      if (truth.size() != proto->size() || !truth.allFinite())
        return Status::InvalidArgument("object '" + o.name + "': " + AspectName(a) + " truth must be " +
                                       std::to_string(proto->size()) + " finite values");
      for (auto& view : o.views) {
        auto shown = Prototype(a, view.properties[size_t(a)]);
        if (!shown.ok()) return Status::InvalidArgument("object '" + o.name + "', a side: " + shown.status().message());
        Eigen::VectorXd& seen = view.truth[size_t(a)];
        if (seen.size() == 0) seen = *shown;
        if (seen.size() != proto->size() || !seen.allFinite())
          return Status::InvalidArgument("object '" + o.name + "': a side's " + AspectName(a) + " truth must be " +
                                         std::to_string(proto->size()) + " finite values");
      }
    }
  }
  return World(std::move(objects), 0);
}

int World::ViewOf(int i, long instance) const {
  const Object& o = objects_[size_t(i)];
  if (o.ViewCount() == 1) return 0;
  // SplitMix64's finaliser over (seed, object, instance).
  uint64_t x = seed_ ^ (uint64_t(i) * 0x9e3779b97f4a7c15ULL) ^ (uint64_t(instance) * 0xbf58476d1ce4e5b9ULL);
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ULL;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebULL;
  x ^= x >> 31;
  return int(x % uint64_t(o.ViewCount()));
}

std::vector<std::pair<int, int>> World::ViewsWith(Aspect a, const std::string& property) const {
  std::vector<std::pair<int, int>> out;
  for (int i = 0; i < size(); i++)
    for (int v = 0; v < objects_[size_t(i)].ViewCount(); v++)
      if (objects_[size_t(i)].ViewProperty(a, v) == property) out.emplace_back(i, v);
  return out;
}

std::vector<int> World::ObjectsWith(Aspect a, const std::string& property) const {
  std::vector<int> out;
  for (int i = 0; i < size(); i++)
    if (objects_[size_t(i)].Property(a) == property) out.push_back(i);
  return out;
}

}  // namespace rmx::sim
