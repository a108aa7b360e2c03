// A simulated world of objects for demos, tests and reproductions: each object has one property in
// each of four aspects (colour, texture, shape, size; Kira 2010, §4) and a true value per aspect,
// drawn around the property's prototype. Seeded and reproducible; no global state. Immutable once
// built, so it may be shared between threads.
#pragma once

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "core/status.h"

namespace rmx::sim {

enum class Aspect { kColor = 0, kTexture = 1, kShape = 2, kSize = 3 };
inline constexpr int kAspectCount = 4;
inline constexpr std::array<Aspect, kAspectCount> kAspects = {Aspect::kColor, Aspect::kTexture, Aspect::kShape,
                                                              Aspect::kSize};

// "color", "texture", "shape", "size".
const char* AspectName(Aspect a);

// The properties of an aspect, in a fixed order, and their true prototypes:
//   color   (true RGB in [0,1]):  red (.80,.15,.15)  green (.20,.65,.25)  blue (.15,.25,.80)
//                                 yellow (.90,.82,.20)  orange (.90,.48,.15)  purple (.50,.20,.65)
//   texture (Gabor response mean, std): smooth (.10,.05)  striped (.60,.35)  dotted (.40,.20)  rough (.30,.45)
//   shape   (curvature, 1/m):     flat (.10)  round (.45)
//   size    (extent width, height in m): small (.30,.35)  large (.70,.80)
// Orange sits between red and yellow, and purple between red and blue, so that under sensor noise
// colours overlap a little.
const std::vector<std::string>& PropertyNames(Aspect a);
// kNotFound naming the aspect's properties when `property` is not one of them.
Result<Eigen::VectorXd> Prototype(Aspect a, const std::string& property);

struct Object {
  using Values = std::array<Eigen::VectorXd, kAspectCount>;  // one value per aspect
  std::string name;                                  // unique in its world, e.g. "obj3"
  std::array<std::string, kAspectCount> properties;  // indexed by Aspect
  Values truth;                                      // true value per aspect; empty = the prototype
  // One side of an object as a camera or laser sees it: its own properties and true values.
  struct View {
    std::array<std::string, kAspectCount> properties;
    Values truth;
  };
  // How the object looks from each of its sides (Kira 2010 §4: 100 images taken while the robots
  // drove around it; a chair's seat and back need not share a colour). Empty = one side, the
  // object's own properties and truth.
  std::vector<View> views;

  const std::string& Property(Aspect a) const { return properties[size_t(a)]; }
  const Eigen::VectorXd& Truth(Aspect a) const { return truth[size_t(a)]; }
  int ViewCount() const { return views.empty() ? 1 : int(views.size()); }
  // What side v shows in aspect a. Precondition: 0 <= v < ViewCount().
  const Eigen::VectorXd& Seen(Aspect a, int v) const {
    return views.empty() ? Truth(a) : views[size_t(v)].truth[size_t(a)];
  }
  const std::string& ViewProperty(Aspect a, int v) const {
    return views.empty() ? Property(a) : views[size_t(v)].properties[size_t(a)];
  }
};

// How World::Make builds a world. The defaults are the original world (and give exactly it).
struct WorldOptions {
  enum class Layout {
    kIndependent,    // each aspect's properties dealt on their own: colour and texture pairs repeat
    kDistinctPairs,  // textures dealt per colour, so that colour + texture pairs repeat as little as
                     // the counts allow (Kira's objects differed in the properties both robots had)
  };
  Layout layout = Layout::kIndependent;
  double spread_scale = 1;  // an object's truth strays ObjectSpread(a) × spread_scale from its prototype
  int views = 1;            // sides per object; > 1 gives each side values of its own:
  double view_scale = 0;    //   the object's truth + an offset of sd ObjectSpread(a) × view_scale,
  double view_change = 0;   //   except that with this probability a side other than the first shows
                            //   another colour (and, on its own draw, another texture) property

  // kInvalidArgument for a non-finite or negative scale, views outside [1, 64] or a view change
  // outside [0, 1].
  Status Validate() const;
};

class World {
 public:
  // How far an object's true value strays from its property's prototype (sd per dimension), so that
  // objects sharing a property still differ: colour .05, texture .03, curvature .04, extent .05.
  static double ObjectSpread(Aspect a);

  // n_objects objects named obj0..obj{n-1}. Properties are dealt evenly (each aspect's property list
  // repeated and shuffled), so every property occurs once n_objects >= 6; true values are drawn
  // around the prototypes with ObjectSpread. The same seed gives the same world.
  static World Make(uint64_t seed, int n_objects);
  // The same with other layouts, spreads and views. Precondition: options.Validate().ok().
  static World Make(uint64_t seed, int n_objects, const WorldOptions& options);

  // A world of exactly these objects; an empty truth is filled with the property's prototype.
  // kInvalidArgument for an empty or duplicate name, an unknown property, or a truth or view offset
  // of the wrong size or with a non-finite value.
  static Result<World> FromObjects(std::vector<Object> objects);

  int size() const { return int(objects_.size()); }
  const std::vector<Object>& objects() const { return objects_; }
  // Precondition: 0 <= i < size().
  const Object& object(int i) const { return objects_[size_t(i)]; }
  // Indices of the objects with `property` in aspect `a`, ascending.
  std::vector<int> ObjectsWith(Aspect a, const std::string& property) const;
  // The (object, side) pairs whose side shows `property` in aspect `a`, in object then side order.
  std::vector<std::pair<int, int>> ViewsWith(Aspect a, const std::string& property) const;
  // The side that instance `instance` of object i shows: a property of the world, not of a sensor,
  // so two robots that look at the same instance (a shared context id) see the same side.
  // Precondition: 0 <= i < size().
  int ViewOf(int i, long instance) const;

 private:
  World(std::vector<Object> objects, uint64_t seed) : objects_(std::move(objects)), seed_(seed) {}
  std::vector<Object> objects_;
  uint64_t seed_ = 0;  // for ViewOf
};

}  // namespace rmx::sim
