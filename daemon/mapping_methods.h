// The per-kind methods by which two robots agree a core::Mapping over rmx/Mapping, other than the
// property mapping (Kira 2010), which lives in transfer/confusion_mapping and the Negotiator itself:
//
//   kappa  (traversability, eq. 1-2): both robots published rmx/Certainty scores (prediction, u) for
//          the shared observations they made; the proposer (the student) estimates κ with itself as
//          student and the responder as teacher, the responder re-estimates it from its own copy of
//          the same evidence (as student: κ' ≈ -κ) and accepts when the two agree within three
//          standard errors. Each stores κ in its own orientation: scalars kappa, theta, kappa_spread.
//   names  (Q-value reuse's χX, χA): the robots declare their variables and actions by name (their
//          learners' feature spaces, in rmx/Announce); the proposer (the robot that will reuse the
//          peer's model) pairs each of the peer's names with its own equal name or the one its
//          config's `correspondence` gives; the responder refuses a proposal that names anything
//          either robot does not declare, saying which.
//
// Pure functions of their inputs (the Negotiator gathers the evidence); thread-safe.
#pragma once

#include <map>
#include <string>
#include <vector>

#include "core/cbor.h"
#include "core/mapping.h"
#include "core/status.h"
#include "store/store.h"
#include "transfer/kappa.h"

namespace rmx::daemon {

// ---- kappa -------------------------------------------------------------------------------------

// Our learner's and the peer's certainty scores paired by context id; the peer learner is the one
// of the peer's learners that shares the most context ids with ours.
struct KappaEvidence {
  std::string own_learner, peer_learner;
  std::vector<transfer::CostPair> pairs;  // student = us, teacher = the peer
};
KappaEvidence PairCertainties(const std::vector<store::CertaintyRecord>& own, const std::string& own_learner,
                              const std::vector<store::CertaintyRecord>& peer);

// The κ mapping we propose (our orientation) from our evidence; kFailedPrecondition (saying how
// many certain pairs there are) when fewer than `min_samples` pairs are certain under θ.
Result<core::Mapping> KappaProposal(const std::string& peer, const std::string& kind, uint64_t version,
                                    const KappaEvidence& evidence, double theta, uint64_t min_samples);
// The wire body of a κ proposal or acceptance (the sender's orientation).
core::Json KappaBody(const core::Mapping& mapping);
// The responder's side: checks a proposal body against its own evidence (same θ as the proposal)
// and returns the mapping to store in its orientation (κ negated). kFailedPrecondition with the
// reason to reject: undecodable body, too little certain evidence of our own, or a κ that disagrees.
Result<core::Mapping> KappaAnswer(const std::string& peer, const std::string& kind, uint64_t version,
                                  const core::Json& body, const KappaEvidence& evidence, uint64_t min_samples);

// ---- names -------------------------------------------------------------------------------------

// Our proposal: core::Mapping pairs (the peer's name -> ours) for each of the peer's names that we
// have under the same name or that `correspondence` (peer name -> our name) maps. kFailedPrecondition
// when `correspondence` names one of our names we do not declare, or when no pair results.
Result<core::Mapping> NamesProposal(const std::string& peer, const std::string& kind, uint64_t version,
                                    const std::vector<std::string>& own_names,
                                    const std::vector<std::string>& peer_names,
                                    const std::map<std::string, std::string>& correspondence);
// Wire body: {"pairs": {responder's name: proposer's name}} — the proposer's mapping as it is.
core::Json NamesBody(const core::Mapping& proposer_mapping);
// The responder's side: every responder name must be one we declare and every proposer name one the
// proposer declares (`peer_names`, from its Announce); else kFailedPrecondition listing them. Returns
// our mapping (the proposer's name -> ours; of several of our names paired with one of theirs, the
// first in name order).
Result<core::Mapping> NamesAnswer(const std::string& peer, const std::string& kind, uint64_t version,
                                  const core::Json& body, const std::vector<std::string>& own_names,
                                  const std::vector<std::string>& peer_names);

}  // namespace rmx::daemon
