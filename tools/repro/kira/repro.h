// repro-kira: Kira 2010 (inter-robot transfer of object classifiers through property mappings),
// reproduced between two real rmxd processes over DDS. The parts:
//   world.cc     the simulated world and the two robots (what each senses, how its properties are
//                trained, the world's ceilings);
//   mapping.cc   (a) correctly mapped properties vs the number of shared instances;
//   transfer.cc  (b) recall / precision of a receiver vs its own training instances per object, in
//                both directions and both colour conditions, with the ablations;
//   report.cc    docs/results/kira.md, kira.json and the PNG plots.
// Every method figure comes from `eval` replies of the receiving daemon; only the ceilings, which
// are properties of the world, are computed in-process (lib/sim/ceiling.h).
#pragma once

#include <functional>
#include <map>
#include <string>
#include <vector>

#include "common/team.h"
#include "core/dataset.h"
#include "core/status.h"
#include "sim/ceiling.h"
#include "sim/sensor.h"
#include "sim/world.h"

namespace rmx::repro::kira {

using tools::Json;

// The paper's protocol (§4): 34 objects, 100 instances each, 70 to train and 30 to test.
inline constexpr int kObjects = 34, kInstances = 100, kTrain = 70;
// Shared context for (b): the paper learned the mapping from "all test instances of the thirty four
// objects" (§4.2), 30 per object; here the robots jointly observe 30 instances of every object that
// are neither the receiver's test instances (kTrain..) nor its own training ones (kTrain - k ..
// kTrain), so that nothing the receiver is scored on has been seen, labelled or not.
inline constexpr int kSharedBegin = 0, kSharedEnd = 30;
inline constexpr int kMaxOwn = kTrain - kSharedEnd;  // own instances per object the receiver may learn from
// Labelled instances per property the robots' property learners train on ("a large amount of stored
// sensor data", §4), drawn from the sides of objects that show the property.
inline constexpr int kPropertyInstances = 200;

// The world's parameters (stated in the report).
sim::WorldOptions KiraWorldOptions();

struct Robot {
  std::string id;
  sim::SensorProfile profile;
  std::string color_domain;  // color.rgb | color.hsv
  bool laser = false;
  // The domains it senses and its property learners over them, in order.
  std::vector<std::string> Domains() const;
  static std::string LearnerOf(const std::string& domain) { return domain.substr(0, domain.find('.')); }
};
// Amigobot: a wireless camera, RGB or HSV (§4.3, third condition). Pioneer: a webcam with another
// colour response and more noise (320×240 against 640×480), and a SICK laser.
Robot Amigobot(bool hsv);
Robot Pioneer();

// Raw features under the same position names on both robots, so that a raw classifier is applied
// position by position, as the paper did (an HSV triple read as RGB when the colour spaces differ).
const std::vector<std::string>& RawCameraNames();
const std::vector<std::string>& RawLaserNames();

// What a robot senses of instances 0..kInstances-1 of every object: every domain's dimensions, then
// the raw aliases; labelled with the object, context ids "objN#k".
core::Dataset Sense(const Robot& r, const sim::World& w, uint64_t sensor_seed);
// Rows of `all` whose instance number is in [begin, end), restricted to `columns` (all when empty).
core::Dataset Instances(const core::Dataset& all, int begin, int end, const std::vector<std::string>& columns = {});
// Labelled training sets of the robot's property learners (learner name -> rows).
Result<std::map<std::string, core::Dataset>> PropertyTraining(const Robot& r, const sim::World& w, uint64_t seed);

// The world's ceilings for a receiver, on its test instances: the Bayes classifier over the shared
// (camera) domains and over every domain it senses, and the property-combination ceiling of the
// shared aspects (lib/sim/ceiling.h).
struct Ceilings {
  sim::Ceiling bayes_shared, bayes_all, properties_shared;
};
Result<Ceilings> WorldCeilings(const Robot& receiver, const sim::World& w, uint64_t sensor_seed);

// A robot's rmxd config: its property learners (trained from ingested sets, no sim source) and the
// object learners given.
Json RobotConfig(const Robot& r, const Json& object_learners, bool merge_auto);
// An object learner over the property learners' memberships (or, with a domain, raw features).
Json ObjectLearner(const std::string& name, const Robot& r, bool raw, const std::string& mode,
                   const Json& merge_from, const Json& options = Json::object());

// Starts both robots, trains their properties and waits until both have; kTimeout naming what is
// missing otherwise.
Status StartAndTrainProperties(tools::Team& t, const std::vector<std::pair<Robot, Json>>& robots,
                               const sim::World& w, uint64_t seed);

// Both robots observe `shared` (their own sensing of the same instances) and each waits until it
// holds the other's memberships of all of them; then `proposer` negotiates the object-svm mapping
// with `responder`. The agreed mapping, or the failure (a failed negotiation is an error, never 0
// pairs).
Result<Json> ObserveAndNegotiate(tools::Team& t, const Robot& proposer, const core::Dataset& proposer_rows,
                                 const Robot& responder, const core::Dataset& responder_rows);

// Correct pairs of a mapping: a robot's property corresponds to the peer's property of the same
// name (both robots' properties are trained from the same world labels).
int CorrectPairs(const Json& mapping);

double Mean(const std::vector<double>& v);
double Sd(const std::vector<double>& v);

}  // namespace rmx::repro::kira

namespace rmx::repro::kira {

// One setting of part (b).
struct Condition {
  std::string name;       // e.g. "amigobot receives, RGB / RGB"
  std::string slug;       // file names: "amigobot-rgb"
  bool paper_direction;   // amigobot receives (Fig. 7); else pioneer receives
  bool hsv;               // amigobot's colours in HSV (Fig. 8)
  bool ablations;         // also the ablation learners
  sim::WorldOptions world;
};

// Figures of one receiver learner: per k, one value per seed.
struct Curve {
  std::map<int, std::vector<double>> recall, precision;
};

struct ConditionResult {
  Condition condition;
  std::map<std::string, Curve> learners;  // receiver learner -> curve
  std::vector<double> correct_pairs, pairs_mapped;  // per seed
  std::vector<Ceilings> ceilings;                   // per seed
  std::vector<double> support_vectors;              // sender's objects classifier, per seed
};

struct Options {
  std::string out = "docs/results";
  int seeds_a = 10, seeds_b = 5, first_seed = 1, domain = 160;
  std::vector<int> shared_counts = {10, 20, 40, 80, 160, 340};  // 10 = the negotiation's min_pairs
  std::vector<int> ks = {0, 1, 2, 5, 10};
  std::vector<double> sweep = {0, 0.3, 0.6};  // (c): view_change, paper direction, RGB
  int sweep_seeds = 3;
  std::string work;  // daemons' folders
  bool keep = false;
};

// The receiver learners of part (b), in report order; the ablations after the main ones.
const std::vector<std::string>& MainLearners();
const std::vector<std::string>& AblationLearners();

// (a): correct pairs and pairs mapped at each shared count, one value per seed; rejections counted.
struct MappingResult {
  std::map<int, std::vector<double>> correct, mapped;
  std::map<int, int> rejected;       // the responder rejected the proposal
  std::map<int, int> none_selected;  // the proposer's evidence selected no pair
};
Result<MappingResult> RunMapping(const Options& o, const std::function<void(const std::string&)>& progress);

// (b): one seed of one condition, added to *result.
Status RunCondition(const Options& o, const Condition& c, int seed, const std::vector<int>& ks,
                    ConditionResult* result);

// The report: kira.md, kira.json and PNG plots in o.out.
Status WriteReport(const Options& o, const MappingResult& a, const std::vector<ConditionResult>& b,
                   const std::vector<ConditionResult>& sweep, double minutes, const std::string& command);

}  // namespace rmx::repro::kira
