// The value function of a "q-reuse" learner (learn/q_reuse_learner.h): its own CMAC and the source
// Q-functions it reuses, Q(s, a) = Σ_sources Q_source(χX(s), χA(a)) + Q_own(s, a) (Barrett 2010,
// §2.2 and §5), with the payload codec and the binding of a mapping to χX and χA. Internal to the
// q-reuse learner's files. A QFunction is a value; a reused source is immutable once reused.
#pragma once

#include <Eigen/Core>
#include <memory>
#include <string>
#include <vector>

#include "core/cbor.h"
#include "core/mapping.h"
#include "core/model.h"
#include "learn/cmac.h"

namespace rmx::learn {

struct QFunction;

// A source Q-function as this learner reuses it: Q_source(χX(s), χA(a)).
struct ReusedSource {
  core::ModelSource id;                  // owner, learner, version and mapping id of the peer model
  std::vector<int> state_from;           // χX: for each source state variable, the own state variable
  std::vector<int> action_to;            // χA: for each own action, the source action, or -1
  double default_value = 0;              // Q of an own action with no source counterpart
  std::shared_ptr<const QFunction> q;    // immutable once reused
};

struct QFunction {
  explicit QFunction(Cmac c) : cmac(std::move(c)) {}
  std::string task;
  std::vector<std::string> state, actions;
  Cmac cmac;
  std::vector<ReusedSource> sources;
};


// Payload, schema 1 (CBOR; numeric arrays as binary little-endian doubles, core/cbor.h):
//   {"q": Q, "episodes": int, "steps": int, "last_reward": number,
//    "recent_rewards": the returns of the last (up to 25) episodes, oldest first}
//   Q = {"task": name, "state": [names], "actions": [names],
//        "ranges": D×2 matrix (lo, hi per state variable), "tilings": T, "tiles": n,
//        "offsets": T×D matrix in [0, 1), "keys": learned tile keys (integers below 2^53, as doubles),
//        "weights": keys × actions matrix,
//        "sources": [{"owner", "learner", "version", "mapping": mapping id,
//                     "state_map": [own state name per source state variable]  (χX),
//                     "action_map": [source action name, or "", per own action]  (χA),
//                     "default": value of an own action with no source counterpart,
//                     "q": Q of the source (which may have sources of its own)}]}

inline constexpr long kMaxTilesLimit = 10000000;  // the "max_tiles" option's upper bound

// Index of `name` in `names`, -1 when absent.
int IndexOf(const std::vector<std::string>& names, const std::string& name);
// Action names carry the "a:" prefix.
bool IsAction(const std::string& name);

// Q(s, ·) with the own CMAC's active tiles of s given (or computed).
Eigen::VectorXd Values(const QFunction& q, const Eigen::VectorXd& s, const std::vector<Cmac::TileKey>& own_tiles);
Eigen::VectorXd Values(const QFunction& q, const Eigen::VectorXd& s);
// The largest share of s's active tiles learned in q's CMAC or, at the mapped state, a source's.
double Familiarity(const QFunction& q, const Eigen::VectorXd& s);
// The mean of Q(s, b) over q's actions b and the states s at the centres of q's learned tiles.
double AverageValue(const QFunction& q);
// The longest chain of sources.
int Depth(const QFunction& q);
// Whether (owner, learner) is among q's sources, at any depth.
bool RestsOn(const QFunction& q, const std::string& owner, const std::string& learner);

core::Json EncodeQ(const QFunction& q);
// Decodes and checks one Q (and, recursively, its sources); kCorrupt naming the problem. The CMAC
// may hold `min_capacity` tiles, or as many as it stores if that is more.
Result<std::shared_ptr<QFunction>> DecodeQ(const core::Json& j, int depth, long min_capacity);
// χX and χA from a mapping (peer name -> own name; empty = the names both have), or
// kInvalidArgument naming what does not fit.
Status Bind(const QFunction& own, const QFunction& peer, const core::Mapping& mapping, ReusedSource* out);

}  // namespace rmx::learn
