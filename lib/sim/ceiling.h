// The world's ceiling for object classification: every reading is given to the object under which
// the sensor's own noise model makes it most likely (Bayes' rule, equal priors, a uniform choice of
// view). No classifier that sees only the same domains does better on average, so a method's figures
// beside it tell the method's loss from the world's (Kira 2010 reproduction, docs/results/kira.md).
#pragma once

#include <string>
#include <vector>

#include "core/status.h"
#include "sim/sensor.h"

namespace rmx::sim {

// For each reading, the index of its most likely object given its values in `domains` (NaN values,
// a missed laser reading, are left out: the miss is as likely for every object). kInvalidArgument
// for a domain the sensor does not sense or a reading that lacks one.
Result<std::vector<int>> MostLikelyObjects(const Sensor& sensor, const std::vector<Reading>& readings,
                                           const std::vector<std::string>& domains);

// The ceiling of the world's property structure (the reading of issue 20 and of Kira's objects, told
// apart by the properties both robots have): the best classifier that knows, for each instance, the
// true properties in `aspects` of the side it shows, and nothing finer, names the object most likely
// to show that combination (sides equally likely; ties to the lower index). Expected macro recall
// and precision over the objects, with equal instances per object (precision 0 for an object never
// named). A method can exceed it by reading how far a value is from its property's prototype, which
// memberships do; the Bayes ceiling above cannot be exceeded.
struct Ceiling {
  double recall = 0, precision = 0;
};
Ceiling PropertyCombinationCeiling(const World& world, const std::vector<Aspect>& aspects);

}  // namespace rmx::sim
