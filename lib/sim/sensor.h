// A simulated robot's sensing of a World: a camera (colour in RGB or HSV, Gabor texture) and
// optionally a laser range finder (curvature, extent), each with its own response and noise, so
// that two robots see the same objects differently. Reproducible from a seed; no global state.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "core/dataset.h"
#include "core/status.h"
#include "sim/world.h"

namespace rmx::sim {

// A sensor domain: named dimensions over one aspect of objects.
//   color.rgb        {r,g,b}           in [0,1]                                       camera
//   color.hsv        {h,s,v}           in [0,1]; h is a fraction of a turn, so it      camera
//                                      wraps: red lies near both h = 0 and h = 1
//   texture.gabor    {mean,std}        Gabor filter response, >= 0                     camera
//   shape.curvature  {curvature}       1/m, >= 0                                       laser
//   size.extent      {width,height}    m, >= 0                                         laser
struct DomainInfo {
  std::string name;
  Aspect aspect;
  std::vector<std::string> dims;
  bool laser;  // sensed by the laser (else by the camera)
};

// All domains above, in that order.
const std::vector<DomainInfo>& Domains();
// nullptr for an unknown domain.
const DomainInfo* FindDomain(const std::string& domain);
const std::vector<std::string>* DomainDims(const std::string& domain);

// How one robot senses. The camera maps the true RGB c to clamp(M·c + offset + noise, 0, 1), then
// converts to the profile's colour space; texture and laser values are truth + noise, clamped at 0.
// A laser reading is missing (NaN) with laser_missing_rate, for both laser domains at once (the
// object was not fully in view). Noise is Gaussian with the given sd, per dimension.
//
// Built-in profiles (ByName):
//   name          space  M, offset                                              colour sd  texture sd
//   rgb-camera    rgb    identity, 0                                            .10        .06
//   hsv-camera    hsv    identity, 0                                            .10        .06
//   warm-camera   rgb    [1.08 .06 0; .02 .95 .02; 0 .04 .78], (.04,.02,-.02)   .11        .07
// and "<name>+laser" for each: the same camera plus a laser with sd .05 and missing rate .10.
struct SensorProfile {
  std::string name;
  std::string color_space = "rgb";  // "rgb" | "hsv"
  Eigen::Matrix3d color_response = Eigen::Matrix3d::Identity();
  Eigen::Vector3d color_offset = Eigen::Vector3d::Zero();
  double color_noise = 0.10;
  double texture_noise = 0.06;
  bool has_laser = false;
  double laser_noise = 0.05;
  double laser_missing_rate = 0.10;

  // kInvalidArgument for an unknown colour space, a non-finite response, a negative or non-finite
  // noise, or a missing rate outside [0, 1).
  Status Validate() const;
  // The domains it senses: its colour domain and texture.gabor, plus the laser domains if it has one.
  std::vector<std::string> SensedDomains() const;

  // kNotFound, listing the known names, for a name that is not built in.
  static Result<SensorProfile> ByName(const std::string& name);
  static const std::vector<std::string>& BuiltinNames();
};

// One look at one object.
struct Reading {
  int object = -1;
  long instance = 0;
  int view = 0;                                   // the side of the object it shows (Object::views)
  std::string context_id;                         // "<object name>#<instance>", e.g. "obj3#17"
  std::map<std::string, Eigen::VectorXd> values;  // per sensed domain; NaN = laser reading missing
};

// A robot's sensor in a world. Instance k of object i is a pure function of (world, profile, seed,
// i, k), so datasets do not depend on call order and two robots looking at the same object index
// and instance number share a context id. Reproducible for a given standard library (its normal
// distribution is not specified bit for bit). Not thread-safe because of Observe(); the const
// methods may be called concurrently.
class Sensor {
 public:
  // Precondition: profile.Validate().ok().
  Sensor(World world, SensorProfile profile, uint64_t seed);

  const World& world() const { return world_; }
  const SensorProfile& profile() const { return profile_; }

  // The object's next instance (numbered per object from 0), i.e. Instance(i, k) for k = 0, 1, ...
  // Precondition: 0 <= object_index < world().size().
  Reading Observe(int object_index);
  // Precondition: 0 <= object_index < world().size(), instance >= 0.
  Reading Instance(int object_index, long instance) const;

  // instances_per_property rows for each property of the domain that some object has (in
  // PropertyNames order), labelled with the property name, drawn round-robin from the objects (the
  // sides of objects, in a world with views) that show it, from a stream independent of Instance() (so they can be held out against it), without
  // missing readings. kInvalidArgument for an unknown domain or a count < 1; kNotFound when this
  // sensor does not sense the domain; kFailedPrecondition if the laser misses nearly always.
  Result<core::Dataset> PropertyTrainingSet(const std::string& domain, int instances_per_property) const;

  // Instances 0..per_object-1 of every object, labelled with the object's name, context ids
  // "obj3#17"; rows of a missed laser reading are NaN. Errors as for PropertyTrainingSet.
  Result<core::Dataset> ObjectInstances(const std::string& domain, int per_object) const;

  // The camera's noise-free reading of view `view` of o, in RGB before noise and clamping (M·c +
  // offset), and what the camera reports for an RGB value with its noise added (clamped to [0,1],
  // in the profile's colour space). Exposed for the world's ceiling (sim/ceiling.h).
  Eigen::Vector3d CameraMean(const Object& o, int view) const;
  Eigen::VectorXd ColorReading(const Eigen::VectorXd& rgb_after_noise) const;


 private:
  // view >= 0 shows that side (property training sets); -1 the world's side of the instance.
  Reading Sample(int object_index, long instance, uint64_t stream, int view = -1) const;
  // The domain, if this sensor senses it; errors as for PropertyTrainingSet.
  Result<const DomainInfo*> Sensed(const std::string& domain, int count) const;

  World world_;
  SensorProfile profile_;
  uint64_t seed_;
  std::vector<long> next_instance_;  // per object, for Observe()
};

}  // namespace rmx::sim
