#include "transfer/property_method.h"

#include <algorithm>
#include <map>

#include "core/cbor.h"
#include "transfer/value_map.h"

namespace rmx::transfer {
namespace {

using core::Json;
using Pairs = std::map<std::string, std::string>;

Pairs Reverse(const Pairs& m) {
  Pairs r;
  for (const auto& [a, b] : m) r[b] = a;
  return r;
}

// The "pairs" object of a body; nullopt when there is none or a value is not a name.
std::optional<Pairs> PairsOf(const core::Bytes& body) {
  auto j = core::FromCbor(body);
  if (!j.ok() || !j->is_object() || !j->contains("pairs") || !(*j)["pairs"].is_object()) return std::nullopt;
  Pairs out;
  for (const auto& [k, v] : (*j)["pairs"].items()) {
    if (!v.is_string()) return std::nullopt;
    out[k] = v.get<std::string>();
  }
  return out;
}

core::Bytes Body(const Pairs& proposer_to_responder, const std::string& reason, const PropertyMapping* evidence) {
  Json body = {{"pairs", proposer_to_responder}, {"reason", reason}};
  if (evidence) body["matrix"] = core::BinaryMatrix(evidence->matrix), body["samples"] = evidence->samples;
  return core::ToCbor(body);
}

// How the paired values correspond on the two robots (value_map.h), fitted by each side from its own
// copy of the evidence when it stores the mapping: it never crosses the wire. Too few complete shared
// observations leave the mapping without one (values copied as they are).
core::ValueMap FittedValueMap(const Pairs& peer_to_own, const PairedMemberships& e) {
  auto fit = FitValueMap(e, peer_to_own);
  return fit.ok() ? std::move(fit).value() : core::ValueMap();
}

// What we store: `peer_to_own` pairs resting on our evidence.
core::Mapping Stored(const NegotiationContext& ctx, Pairs peer_to_own, const PropertyMapping& m,
                     const PairedMemberships& e) {
  core::Mapping out;
  out.peer = ctx.peer;
  out.kind = ctx.kind;
  out.version = ctx.version;
  out.pairs = std::move(peer_to_own);
  out.evidence = m.matrix;
  out.samples = uint64_t(m.samples);
  out.evidence_rows = e.own_names;
  out.evidence_cols = e.peer_names;
  out.values = FittedValueMap(out.pairs, e);
  return out;
}

struct Computed {
  PairedMemberships evidence;
  PropertyMapping mapping;
};

// Our observations and the peer's, paired; kFailedPrecondition when fewer than min_pairs.
Result<PairedMemberships> Paired(const NegotiationContext& ctx, long min_pairs) {
  return PairMemberships(ctx.evidence->Memberships(ctx.self), ctx.evidence->Memberships(ctx.peer), ctx.peer, min_pairs);
}

Result<Computed> Compute(const NegotiationContext& ctx, PairedMemberships evidence) {
  Computed c;
  c.evidence = std::move(evidence);
  SelectionOptions o;
  o.threshold = ctx.settings.threshold;
  o.mutual = ctx.settings.mutual;
  RMX_ASSIGN_OR_RETURN(c.mapping, MapProperties(c.evidence, o, ctx.settings.min_pairs));
  return c;
}

// How many shared observations the proposal says it rests on (0 when it does not say).
long SamplesOf(const core::Bytes& body) {
  auto j = core::FromCbor(body);
  if (!j.ok() || !j->is_object() || !j->contains("samples") || !(*j)["samples"].is_number_integer()) return 0;
  return (*j)["samples"].get<long>();
}

}  // namespace

Result<PairedMemberships> PairMemberships(const std::vector<core::Memberships>& own,
                                          const std::vector<core::Memberships>& peer, const std::string& peer_id,
                                          long min_pairs) {
  std::map<std::string, const core::Memberships*> by_id;
  for (const auto& c : peer) by_id[c.context_id] = &c;
  std::vector<std::pair<const core::Memberships*, const core::Memberships*>> pairs;
  for (const auto& c : own)
    if (auto it = by_id.find(c.context_id); it != by_id.end()) pairs.emplace_back(&c, it->second);
  PairedMemberships e;
  if (!pairs.empty()) {
    e.own_names = pairs.back().first->names;
    e.peer_names = pairs.back().second->names;
  }
  std::vector<std::pair<const core::Memberships*, const core::Memberships*>> usable;
  for (const auto& p : pairs)
    if (p.first->names == e.own_names && p.second->names == e.peer_names) usable.push_back(p);
  e.own.resize(long(usable.size()), long(e.own_names.size()));
  e.peer.resize(long(usable.size()), long(e.peer_names.size()));
  for (size_t i = 0; i < usable.size(); i++) {
    for (size_t j = 0; j < e.own_names.size(); j++) e.own(long(i), long(j)) = usable[i].first->values[j];
    for (size_t k = 0; k < e.peer_names.size(); k++) e.peer(long(i), long(k)) = usable[i].second->values[k];
    e.context_ids.push_back(usable[i].first->context_id);
  }
  if (long(usable.size()) < min_pairs)
    return Status::FailedPrecondition("no shared evidence with " + peer_id + ": " + std::to_string(usable.size()) +
                                      " paired observations (need " + std::to_string(min_pairs) +
                                      "; both robots must observe the same context ids)");
  return e;
}

Result<Offer> PropertyMethod::Propose(const NegotiationContext& ctx) const {
  RMX_ASSIGN_OR_RETURN(PairedMemberships e, Paired(ctx, ctx.settings.min_pairs));
  RMX_ASSIGN_OR_RETURN(Computed c, Compute(ctx, std::move(e)));
  return Offer{Stored(ctx, Reverse(c.mapping.own_to_peer), c.mapping, c.evidence),
               Body(c.mapping.own_to_peer, "", &c.mapping)};
}

Answer PropertyMethod::Respond(const NegotiationContext& ctx, const core::Bytes& proposal) const {
  const auto answer = Judge(ctx, proposal);
  if (answer.verdict == Answer::Verdict::kAccept || answer.verdict == Answer::Verdict::kLacksEvidence) return answer;
  // A counter-proposal or a rejection resting on fewer shared observations than the proposer holds
  // may only mean that some of its memberships have not reached us yet.
  auto paired = Paired(ctx, 0);
  const long ours = paired.ok() ? long(paired->context_ids.size()) : 0, theirs = SamplesOf(proposal);
  if (ours < theirs)
    return Answer::LacksEvidence("we hold " + std::to_string(ours) + " of the " + std::to_string(theirs) +
                                 " shared observations the proposal rests on (" + answer.reason + ")");
  return answer;
}

Answer PropertyMethod::Judge(const NegotiationContext& ctx, const core::Bytes& proposal) {
  const auto proposed = PairsOf(proposal);  // proposer's name -> ours
  if (!proposed) return Answer::Reject("undecodable proposal");
  auto paired = Paired(ctx, ctx.settings.min_pairs);
  if (!paired.ok()) return Answer::LacksEvidence(paired.status().message());
  auto mine = Compute(ctx, std::move(paired).value());
  if (!mine.ok()) return Answer::Reject(mine.status().message());
  // Names the proposal uses must exist on both sides, as our evidence knows them.
  const PairedMemberships& e = mine->evidence;
  std::string unknown;
  for (const auto& [theirs, ours] : *proposed) {
    if (std::find(e.peer_names.begin(), e.peer_names.end(), theirs) == e.peer_names.end()) unknown += " " + theirs;
    if (std::find(e.own_names.begin(), e.own_names.end(), ours) == e.own_names.end()) unknown += " " + ours;
  }
  if (!unknown.empty()) return Answer::Reject("names properties that are not in the shared evidence:" + unknown);
  const Pairs my_view = Reverse(mine->mapping.own_to_peer);  // theirs -> ours, as our evidence sees it
  if (my_view == *proposed)
    return {Answer::Verdict::kAccept, {Stored(ctx, my_view, mine->mapping, e), Body(*proposed, "", &mine->mapping)}, ""};
  Pairs both;  // theirs -> ours, supported by both matrices
  for (const auto& [theirs, ours] : *proposed)
    if (auto it = my_view.find(theirs); it != my_view.end() && it->second == ours) both[theirs] = ours;
  if (both.empty()) return Answer::Reject("our evidence supports none of the proposed pairs");
  const std::string why = "our evidence supports " + std::to_string(both.size()) + " of the " +
                          std::to_string(proposed->size()) + " pairs";
  return {Answer::Verdict::kCounter, {Stored(ctx, both, mine->mapping, e), Body(both, why, nullptr)}, why};
}

Result<Offer> PropertyMethod::AcceptCounter(const NegotiationContext& ctx, const Offer& ours,
                                            const core::Bytes& counter) const {
  auto j = core::FromCbor(counter);
  Pairs pairs;  // ours -> theirs
  if (j.ok() && j->is_object() && j->contains("pairs") && (*j)["pairs"].is_object())
    for (const auto& [k, v] : (*j)["pairs"].items())
      if (v.is_string()) pairs[k] = v.get<std::string>();
  const Pairs proposed = PairsOf(ours.body).value_or(Pairs{});  // what we proposed: ours -> theirs
  for (const auto& [own, theirs] : pairs) {
    auto it = proposed.find(own);
    if (it == proposed.end() || it->second != theirs)
      return Status::FailedPrecondition("counter-proposal pair " + own + "=" + theirs +
                                        " is not supported by our evidence");
  }
  Offer accepted = ours;
  accepted.mapping.pairs = Reverse(pairs);
  accepted.body = Body(pairs, "", nullptr);
  // Fewer pairs than we proposed: the value map is fitted again, for these.
  auto paired = Paired(ctx, 0);
  accepted.mapping.values = paired.ok() ? FittedValueMap(accepted.mapping.pairs, *paired) : core::ValueMap();
  return accepted;
}

std::optional<core::Bytes> PropertyMethod::Restated(const core::Mapping& agreed, const core::Bytes& proposal) const {
  const auto proposed = PairsOf(proposal);
  if (!proposed || *proposed != agreed.pairs) return std::nullopt;
  return Body(*proposed, "", nullptr);
}

}  // namespace rmx::transfer
