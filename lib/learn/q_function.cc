#include "learn/q_function.h"

#include <algorithm>
#include <cmath>

#include "learn/model_checks.h"
#include "learn/q_reuse_learner.h"

namespace rmx::learn {

using Eigen::MatrixXd;
using Eigen::VectorXd;
using TileKey = Cmac::TileKey;

int IndexOf(const std::vector<std::string>& names, const std::string& name) {
  auto it = std::find(names.begin(), names.end(), name);
  return it == names.end() ? -1 : int(it - names.begin());
}

bool IsAction(const std::string& name) { return name.compare(0, 2, "a:") == 0; }

namespace {

VectorXd Project(const ReusedSource& src, const VectorXd& s) {
  VectorXd p(long(src.state_from.size()));
  for (size_t i = 0; i < src.state_from.size(); i++) p[long(i)] = s[src.state_from[i]];
  return p;
}

}  // namespace

// Q(s, ·) = Σ_sources Q_source(χX(s), χA(·)) + Q_own(s, ·)   (Barrett 2010, §2.2 and §5)
VectorXd Values(const QFunction& q, const VectorXd& s, const std::vector<TileKey>& own_tiles) {
  VectorXd out = q.cmac.Values(own_tiles);
  for (const auto& src : q.sources) {
    const VectorXd p = Project(src, s);
    const VectorXd v = Values(*src.q, p, src.q->cmac.ActiveTiles(p));
    for (long a = 0; a < out.size(); a++) {
      const int b = src.action_to[size_t(a)];
      out[a] += b >= 0 ? v[b] : src.default_value;
    }
  }
  return out;
}

VectorXd Values(const QFunction& q, const VectorXd& s) { return Values(q, s, q.cmac.ActiveTiles(s)); }

// The largest share of s's active tiles learned in q's CMAC or, at the mapped state, a source's.
double Familiarity(const QFunction& q, const VectorXd& s) {
  int learned = 0;
  for (TileKey k : q.cmac.ActiveTiles(s)) learned += q.cmac.Holds(k) ? 1 : 0;
  double f = double(learned) / q.cmac.Tilings();
  for (const auto& src : q.sources) f = std::max(f, Familiarity(*src.q, Project(src, s)));
  return f;
}

// The mean of Q(s, b) over q's actions b and the states s at the centres of q's learned tiles. With
// no tile of its own, Q is its sources' (mapped or defaulted) values, whose average is theirs.
double AverageValue(const QFunction& q) {
  if (q.cmac.LearnedTiles() == 0) {
    double sum = 0;
    for (const auto& src : q.sources) sum += src.default_value;
    return sum;
  }
  double sum = 0;
  for (TileKey k : q.cmac.Keys()) sum += Values(q, q.cmac.TileCentre(k)).mean();
  return sum / double(q.cmac.LearnedTiles());
}

int Depth(const QFunction& q) {
  int d = 0;
  for (const auto& src : q.sources) d = std::max(d, 1 + Depth(*src.q));
  return d;
}

bool RestsOn(const QFunction& q, const std::string& owner, const std::string& learner) {
  for (const auto& src : q.sources)
    if ((src.id.owner == owner && src.id.learner == learner) || RestsOn(*src.q, owner, learner)) return true;
  return false;
}

core::Json EncodeQ(const QFunction& q) {
  const Cmac& c = q.cmac;
  MatrixXd ranges(c.Dims(), 2);
  for (int d = 0; d < c.Dims(); d++) ranges.row(d) << c.Ranges()[size_t(d)].first, c.Ranges()[size_t(d)].second;
  std::vector<double> keys(c.Keys().begin(), c.Keys().end());  // exact: keys are below 2^53
  core::Json sources = core::Json::array();
  for (const auto& src : q.sources) {
    std::vector<std::string> state_map, action_map;
    for (int i : src.state_from) state_map.push_back(q.state[size_t(i)]);
    for (int b : src.action_to) action_map.push_back(b >= 0 ? src.q->actions[size_t(b)] : "");
    sources.push_back({{"owner", src.id.owner},
                       {"learner", src.id.learner},
                       {"version", src.id.version},
                       {"mapping", src.id.mapping},
                       {"state_map", state_map},
                       {"action_map", action_map},
                       {"default", src.default_value},
                       {"q", EncodeQ(*src.q)}});
  }
  return {{"task", q.task},
          {"state", q.state},
          {"actions", q.actions},
          {"ranges", core::BinaryMatrix(ranges)},
          {"tilings", c.Tilings()},
          {"tiles", c.TilesPerDim()},
          {"offsets", core::BinaryMatrix(c.Offsets())},
          {"keys", core::BinaryDoubles(keys.data(), keys.size())},
          {"weights", core::BinaryMatrix(c.WeightMatrix())},
          {"sources", std::move(sources)}};
}

static Status CheckNames(const std::vector<std::string>& names, bool actions, const std::string& what) {
  if (names.empty()) return Status::Corrupt("no " + what);
  for (size_t i = 0; i < names.size(); i++) {
    if (names[i].empty() || IsAction(names[i]) != actions)
      return Status::Corrupt(what + ": '" + names[i] + "' is not a valid " + (actions ? "action" : "state variable") +
                             " name");
    if (std::count(names.begin(), names.end(), names[i]) > 1)
      return Status::Corrupt(what + ": '" + names[i] + "' appears twice");
  }
  return Status::Ok();
}

Result<std::shared_ptr<QFunction>> DecodeQ(const core::Json& j, int depth, long min_capacity) {
  if (depth > QReuseLearner::kMaxSourceDepth)
    return Status::Corrupt("sources are chained deeper than " + std::to_string(QReuseLearner::kMaxSourceDepth));
  RMX_ASSIGN_OR_RETURN(std::string task, core::StringField(j, "task"));
  RMX_ASSIGN_OR_RETURN(std::vector<std::string> state, core::StringsField(j, "state"));
  RMX_ASSIGN_OR_RETURN(std::vector<std::string> actions, core::StringsField(j, "actions"));
  RMX_RETURN_IF_ERROR(CheckNames(state, false, "state variables"));
  RMX_RETURN_IF_ERROR(CheckNames(actions, true, "actions"));
  const long dims = long(state.size()), n_actions = long(actions.size());
  RMX_ASSIGN_OR_RETURN(const core::Json* rj, core::Field(j, "ranges"));
  RMX_ASSIGN_OR_RETURN(MatrixXd ranges, core::ReadMatrix(*rj, "ranges", dims, 2));
  RMX_ASSIGN_OR_RETURN(int64_t tilings, core::IntField(j, "tilings"));
  RMX_ASSIGN_OR_RETURN(int64_t tiles, core::IntField(j, "tiles"));
  if (tilings < 1 || tilings > Cmac::kMaxTilings || tiles < 1 || tiles > Cmac::kMaxTiles)
    return Status::Corrupt("tilings " + std::to_string(tilings) + " or tiles " + std::to_string(tiles) +
                           " out of range");
  RMX_ASSIGN_OR_RETURN(const core::Json* oj, core::Field(j, "offsets"));
  RMX_ASSIGN_OR_RETURN(MatrixXd offsets, core::ReadMatrix(*oj, "offsets", tilings, dims));
  RMX_ASSIGN_OR_RETURN(const core::Json* kj, core::Field(j, "keys"));
  RMX_ASSIGN_OR_RETURN(std::vector<double> raw_keys, core::ReadDoubles(*kj, "keys"));
  if (long(raw_keys.size()) > kMaxTilesLimit) return Status::Corrupt("more than 10^7 tiles");
  std::vector<TileKey> keys(raw_keys.size());
  for (size_t i = 0; i < raw_keys.size(); i++) {
    const double k = raw_keys[i];
    if (!(k >= 0 && k < double(Cmac::kMaxKeys)) || k != std::floor(k))
      return Status::Corrupt("a tile key is not an integer in [0, 2^53)");
    keys[i] = TileKey(k);
  }
  RMX_ASSIGN_OR_RETURN(const core::Json* wj, core::Field(j, "weights"));
  RMX_ASSIGN_OR_RETURN(MatrixXd weights, core::ReadMatrix(*wj, "weights", long(keys.size()), n_actions));

  std::vector<std::pair<double, double>> r(static_cast<size_t>(dims));
  for (long d = 0; d < dims; d++) r[size_t(d)] = {ranges(d, 0), ranges(d, 1)};
  auto cmac = Cmac::WithOffsets(std::move(r), int(tilings), int(tiles), int(n_actions), std::move(offsets),
                                std::max({min_capacity, long(keys.size()), 1L}));
  if (!cmac.ok()) return Status::Corrupt(cmac.status().message());
  Status s = cmac->SetWeights(keys, weights);
  if (!s.ok()) return Status::Corrupt(s.message());
  auto q = std::make_shared<QFunction>(std::move(cmac).value());
  q->task = std::move(task);
  q->state = std::move(state);
  q->actions = std::move(actions);

  RMX_ASSIGN_OR_RETURN(const core::Json* sj, core::Field(j, "sources"));
  if (!sj->is_array()) return Status::Corrupt("sources is not an array");
  for (const auto& e : *sj) {
    ReusedSource src;
    RMX_ASSIGN_OR_RETURN(src.id.owner, core::StringField(e, "owner"));
    RMX_ASSIGN_OR_RETURN(src.id.learner, core::StringField(e, "learner"));
    RMX_ASSIGN_OR_RETURN(int64_t version, core::IntField(e, "version"));
    if (version < 0) return Status::Corrupt("a source has a negative version");
    src.id.version = uint64_t(version);
    RMX_ASSIGN_OR_RETURN(src.id.mapping, core::StringField(e, "mapping"));
    const std::string who = "source " + core::ModelId(src.id.owner, src.id.learner, src.id.version);
    RMX_ASSIGN_OR_RETURN(src.default_value, core::NumberField(e, "default"));
    if (!std::isfinite(src.default_value)) return Status::Corrupt(who + ": default is not finite");
    RMX_ASSIGN_OR_RETURN(const core::Json* qj, core::Field(e, "q"));
    auto sq = DecodeQ(*qj, depth + 1, 1);
    if (!sq.ok()) return sq.status().Annotate(who);
    src.q = std::move(sq).value();
    RMX_ASSIGN_OR_RETURN(std::vector<std::string> state_map, core::StringsField(e, "state_map"));
    RMX_ASSIGN_OR_RETURN(std::vector<std::string> action_map, core::StringsField(e, "action_map"));
    if (state_map.size() != src.q->state.size() || action_map.size() != q->actions.size())
      return Status::Corrupt(who + ": its mapping has the wrong size");
    for (const auto& name : state_map) {
      src.state_from.push_back(IndexOf(q->state, name));
      if (src.state_from.back() < 0) return Status::Corrupt(who + ": its mapping names unknown '" + name + "'");
    }
    for (const auto& name : action_map) {
      src.action_to.push_back(name.empty() ? -1 : IndexOf(src.q->actions, name));
      if (!name.empty() && src.action_to.back() < 0)
        return Status::Corrupt(who + ": its mapping names unknown '" + name + "'");
    }
    q->sources.push_back(std::move(src));
  }
  return q;
}

Status Bind(const QFunction& own, const QFunction& peer, const core::Mapping& mapping, ReusedSource* out) {
  std::vector<int> state_from(peer.state.size(), -1);
  std::vector<int> action_to(own.actions.size(), -1);
  std::vector<std::string> action_from(own.actions.size());  // for the duplicate message
  const auto pair = [&](const std::string& from, const std::string& to) -> Status {
    const bool action = IsAction(from);
    const int p = IndexOf(action ? peer.actions : peer.state, from);
    if (p < 0)
      return Status::InvalidArgument("mapping names '" + from + "', which the peer's Q-function does not have (" +
                                     (action ? "actions " + JoinNames(peer.actions) : "state " + JoinNames(peer.state)) + ")");
    if (IsAction(to) != action)
      return Status::InvalidArgument("mapping pairs " + std::string(action ? "action" : "state variable") + " '" +
                                     from + "' with '" + to + "', which is not " + (action ? "an action" : "a state variable"));
    const int o = IndexOf(action ? own.actions : own.state, to);
    if (o < 0)
      return Status::InvalidArgument("mapping names '" + to + "', which this learner does not have (" +
                                     (action ? "actions " + JoinNames(own.actions) : "state " + JoinNames(own.state)) + ")");
    if (!action) {
      state_from[size_t(p)] = o;
    } else {
      if (action_to[size_t(o)] >= 0)
        return Status::InvalidArgument("mapping pairs both '" + action_from[size_t(o)] + "' and '" + from +
                                       "' with action '" + to + "'");
      action_to[size_t(o)] = p;
      action_from[size_t(o)] = from;
    }
    return Status::Ok();
  };
  if (mapping.pairs.empty()) {
    for (const auto& n : peer.state)
      if (IndexOf(own.state, n) >= 0) RMX_RETURN_IF_ERROR(pair(n, n));
    for (const auto& n : peer.actions)
      if (IndexOf(own.actions, n) >= 0) RMX_RETURN_IF_ERROR(pair(n, n));
  } else {
    for (const auto& [from, to] : mapping.pairs) RMX_RETURN_IF_ERROR(pair(from, to));
  }
  for (size_t i = 0; i < peer.state.size(); i++)
    if (state_from[i] < 0)
      return Status::InvalidArgument("peer state variable '" + peer.state[i] +
                                     "' has no counterpart in this learner's state " + JoinNames(own.state));
  out->state_from = std::move(state_from);
  out->action_to = std::move(action_to);
  return Status::Ok();
}


}  // namespace rmx::learn
