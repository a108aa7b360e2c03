// (a) Correctly mapped properties vs the number of shared instances (Kira 2010 §4.2, Fig. 5): the
// receiver of the paper's direction (amigobot, camera only) negotiates with the pioneer from n
// shared instances.
#include <cmath>

#include "repro.h"

namespace rmx::repro::kira {

Result<MappingResult> RunMapping(const Options& o, const std::function<void(const std::string&)>& progress) {
  MappingResult out;
  const Robot proposer = Amigobot(false), responder = Pioneer();
  for (int seed = o.first_seed; seed < o.first_seed + o.seeds_a; seed++) {
    const sim::World w = sim::World::Make(uint64_t(seed), kObjects, KiraWorldOptions());
    const core::Dataset ps = Sense(proposer, w, 3000 + uint64_t(seed)), rs = Sense(responder, w, 4000 + uint64_t(seed));
    for (int n : o.shared_counts) {
      progress("seed " + std::to_string(seed) + ", " + std::to_string(n) + " shared instances");
      RMX_ASSIGN_OR_RETURN(auto team, tools::Team::Create(o.domain, o.work + "/a-" + std::to_string(seed) + "-" +
                                                                        std::to_string(n)));
      const std::vector<std::pair<Robot, Json>> robots = {{proposer, RobotConfig(proposer, Json::array(), false)},
                                                          {responder, RobotConfig(responder, Json::array(), false)}};
      RMX_RETURN_IF_ERROR(StartAndTrainProperties(*team, robots, w, uint64_t(seed)));
      // Exactly n instances: the first n in object order of the first ceil(n/34) per object.
      const int per_object = (n + kObjects - 1) / kObjects;
      const core::Dataset p = Instances(ps, 0, per_object).Slice(0, n), r = Instances(rs, 0, per_object).Slice(0, n);
      auto mapping = ObserveAndNegotiate(*team, proposer, p, responder, r);
      if (!mapping.ok()) {
        // Nothing is agreed when the proposer's evidence selects no pair or the responder's supports
        // none of the proposed ones: the report says how often. Anything else (no answer, missing
        // evidence) is a failure.
        const std::string& why = mapping.status().message();
        if (why.find("select no property pair") != std::string::npos) out.none_selected[n]++;
        else if (why.find("reject") != std::string::npos) out.rejected[n]++;
        else return mapping.status();
        out.correct[n].push_back(0);
        out.mapped[n].push_back(0);
        continue;
      }
      out.correct[n].push_back(CorrectPairs(*mapping));
      out.mapped[n].push_back(double((*mapping)["pairs"].size()));
    }
  }
  return out;
}

}  // namespace rmx::repro::kira
