// (b) Recall / precision of a receiver vs its own training instances per object (Kira 2010 §4.3,
// Fig. 7 and 8): own learning, transfer and transfer + learning, with memberships and raw features.
#include <chrono>

#include "repro.h"

namespace rmx::repro::kira {

using namespace std::chrono_literals;

const std::vector<std::string>& MainLearners() {
  static const std::vector<std::string> l = {"objects-own", "objects-transfer", "objects-transfer-learn",
                                             "raw-own",     "raw-transfer",     "raw-transfer-learn"};
  return l;
}

// objects-transfer-learn without the mapping's value map; both robots at C = 10 (the previous
// default: a harder margin, fewer support vectors sent); and own learning and transfer + learning
// reading memberships as they are (temperature 1, the paper's s(i,p)) instead of s^(1/8).
const std::vector<std::string>& AblationLearners() {
  static const std::vector<std::string> l = {"objects-transfer-learn-novm", "objects-transfer-learn-c10",
                                             "objects-own-t1", "objects-transfer-learn-t1"};
  return l;
}

namespace {

// Learners that learn from the receiver's own instances ("transfer" alone does not).
bool LearnsFromOwn(const std::string& l) { return l.find("-own") != std::string::npos || l.find("-learn") != std::string::npos; }

Json SenderLearners(const Robot& s, bool ablations) {
  const Json none = Json::array({"nobody"});
  Json l = {ObjectLearner("objects", s, false, "transfer", none), ObjectLearner("raw", s, true, "transfer", none)};
  if (ablations) l.push_back(ObjectLearner("objects-c10", s, false, "transfer", none, {{"c", 10}}));
  return l;
}

Json ReceiverLearners(const Robot& r, const Robot& s, bool ablations) {
  const Json none = Json::array({"nobody"});
  const Json from = {s.id + "/objects"}, from_raw = {s.id + "/raw"};
  Json l = {ObjectLearner("objects-own", r, false, "transfer", none),
            ObjectLearner("objects-transfer", r, false, "transfer", from),
            ObjectLearner("objects-transfer-learn", r, false, "transfer+learn", from),
            ObjectLearner("raw-own", r, true, "transfer", none),
            ObjectLearner("raw-transfer", r, true, "transfer", from_raw),
            ObjectLearner("raw-transfer-learn", r, true, "transfer+learn", from_raw)};
  if (ablations) {
    l.push_back(ObjectLearner("objects-transfer-learn-novm", r, false, "transfer+learn", from, {{"value_map", false}}));
    l.push_back(ObjectLearner("objects-transfer-learn-c10", r, false, "transfer+learn", Json{s.id + "/objects-c10"},
                              {{"c", 10}}));
    l.push_back(ObjectLearner("objects-own-t1", r, false, "transfer", none, {{"membership_temperature", 1}}));
    l.push_back(ObjectLearner("objects-transfer-learn-t1", r, false, "transfer+learn", from,
                              {{"membership_temperature", 1}}));
  }
  return l;
}

std::vector<std::string> Learners(bool ablations) {
  std::vector<std::string> l = MainLearners();
  if (ablations) l.insert(l.end(), AblationLearners().begin(), AblationLearners().end());
  return l;
}

}  // namespace

Status RunCondition(const Options& o, const Condition& c, int seed, const std::vector<int>& ks, ConditionResult* result) {
  const Robot amigobot = Amigobot(c.hsv), pioneer = Pioneer();
  const Robot& receiver = c.paper_direction ? amigobot : pioneer;
  const Robot& sender = c.paper_direction ? pioneer : amigobot;
  const sim::World w = sim::World::Make(uint64_t(seed), kObjects, c.world);
  const uint64_t receiver_seed = 3000 + uint64_t(seed), sender_seed = 4000 + uint64_t(seed);
  const core::Dataset rs = Sense(receiver, w, receiver_seed), ss = Sense(sender, w, sender_seed);
  RMX_ASSIGN_OR_RETURN(Ceilings ceil, WorldCeilings(receiver, w, receiver_seed));
  result->ceilings.push_back(ceil);

  RMX_ASSIGN_OR_RETURN(auto team, tools::Team::Create(o.domain + 1, o.work + "/b-" + c.slug + "-" + std::to_string(seed)));
  tools::Team& t = *team;
  RMX_RETURN_IF_ERROR(StartAndTrainProperties(t, {{sender, RobotConfig(sender, SenderLearners(sender, c.ablations), false)},
                                                  {receiver, RobotConfig(receiver, ReceiverLearners(receiver, sender, c.ablations), true)}},
                                              w, uint64_t(seed)));
  // The receiver proposes the mapping from the shared context (and learns its value map).
  RMX_ASSIGN_OR_RETURN(Json mapping, ObserveAndNegotiate(t, receiver, Instances(rs, kSharedBegin, kSharedEnd), sender,
                                                         Instances(ss, kSharedBegin, kSharedEnd)));
  result->correct_pairs.push_back(CorrectPairs(mapping));
  result->pairs_mapped.push_back(double(mapping["pairs"].size()));

  // The sender learns its objects from 70 instances per object and publishes its classifiers.
  const core::Dataset s_train = Instances(ss, 0, kTrain);
  std::vector<std::string> sent = {"objects", "raw"};
  if (c.ablations) sent.push_back("objects-c10");
  for (const auto& l : sent) {
    RMX_RETURN_IF_ERROR(t.Ingest(sender.id, l, s_train).status());
    RMX_RETURN_IF_ERROR(t.Call(sender.id, "train", {{"learner", l}}, 900s).status());
  }
  auto sender_stats = t.Call(sender.id, "stats");
  if (sender_stats.ok())
    for (const auto& l : (*sender_stats)["learners"])
      if (l.value("name", "") == "objects" && l.contains("figures") && l["figures"].contains("support_vectors"))
        result->support_vectors.push_back(l["figures"]["support_vectors"].get<double>());
  // The receiver merges them (auto policy; no own instance yet: adopted unverified).
  const std::vector<std::string> learners = Learners(c.ablations);
  RMX_RETURN_IF_ERROR(t.WaitUntil(
      [&] {
        for (const auto& l : learners)
          if (l.find("transfer") != std::string::npos && t.Model(receiver.id, receiver.id, l).is_null()) return false;
        return true;
      },
      600s, "the receiver to merge"));
  const core::Dataset test = Instances(rs, kTrain, kInstances);
  int have = 0;
  for (int k : ks) {
    if (k > have) {  // fresh own instances each step, never a test or shared one
      const core::Dataset more = Instances(rs, kTrain - k, kTrain - have);
      for (const auto& l : learners) {
        if (!LearnsFromOwn(l)) continue;
        RMX_RETURN_IF_ERROR(t.Ingest(receiver.id, l, more).status());
        RMX_RETURN_IF_ERROR(t.Call(receiver.id, "train", {{"learner", l}}, 900s).status());
      }
      have = k;
    }
    for (const auto& l : learners) {
      double recall = 0, precision = 0;
      if (k > 0 || l.find("transfer") != std::string::npos) {  // an untrained learner recalls nothing
        RMX_ASSIGN_OR_RETURN(Json e, t.Eval(receiver.id, l, test));
        recall = e["macro_recall"].get<double>();
        precision = e["macro_precision"].get<double>();
      }
      result->learners[l].recall[k].push_back(recall);
      result->learners[l].precision[k].push_back(precision);
    }
  }
  return Status::Ok();
}

}  // namespace rmx::repro::kira
