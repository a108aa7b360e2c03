#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "core/cbor.h"
#include "transfer/mapping_method.h"

namespace rmx::transfer {
namespace {

// Two robots' memberships of 60 shared instances in two properties; the peer's run lower (its
// camera sees them so), u_own = 0.5 u_peer + 0.45 in u = s^(1/8).
class Evidence final : public EvidenceView {
 public:
  Evidence() {
    std::mt19937_64 rng(3);
    std::uniform_real_distribution<double> u(0.3, 1.0);
    for (int i = 0; i < 60; i++) {
      const double a = u(rng), b = u(rng);
      const std::string id = "obj#" + std::to_string(i);
      // Each instance clearly in one property, as memberships are.
      const double ua = i % 2 ? a : 0.3 * a, ub = i % 2 ? 0.3 * b : b;
      peer_.push_back({"peer", id, 0, {"color:rot", "color:blau"}, {std::pow(ua, 8), std::pow(ub, 8)}});
      own_.push_back({"me", id, 0, {"color:red", "color:blue"},
                      {std::pow(0.5 * ua + 0.45, 8), std::pow(0.5 * ub + 0.45, 8)}});
    }
  }
  std::vector<core::Memberships> Memberships(const std::string& robot) const override {
    return robot == "me" ? own_ : peer_;
  }
  std::vector<core::CertaintyScore> Certainties(const std::string&) const override { return {}; }
  std::vector<std::string> OwnNames(const std::string&) const override { return {}; }
  std::vector<std::string> PeerNames(const std::string&, const std::string&) const override { return {}; }

 private:
  std::vector<core::Memberships> own_, peer_;
};

TEST(PropertyMethodValueMap, TheProposersMappingCarriesAValueMapFittedFromItsEvidence) {
  const MappingMethod* m = FindMappingMethod("properties");
  ASSERT_NE(m, nullptr);
  Evidence e;
  NegotiationContext ctx;
  ctx.self = "me";
  ctx.peer = "peer";
  ctx.kind = "object-svm";
  ctx.version = 1;
  ctx.evidence = &e;
  auto offer = m->Propose(ctx);
  ASSERT_TRUE(offer.ok()) << offer.status().ToString();
  const core::Mapping& mapping = offer->mapping;
  EXPECT_EQ(mapping.pairs, (std::map<std::string, std::string>{{"color:blau", "color:blue"}, {"color:rot", "color:red"}}));
  ASSERT_FALSE(mapping.values.empty());
  ASSERT_EQ(mapping.values.own.size(), 2u);
  // Carried through it, a peer membership lands where ours is.
  for (double ua : {0.4, 0.7, 0.95}) {
    const Eigen::VectorXd x = (Eigen::VectorXd(2) << std::pow(ua, 8), std::pow(0.3 * ua, 8)).finished();
    const Eigen::VectorXd y = mapping.values.Apply({"color:rot", "color:blau"}, x);
    const long red = mapping.values.own[0] == "color:red" ? 0 : 1;
    EXPECT_NEAR(std::pow(y[red], 1.0 / 8), 0.5 * ua + 0.45, 0.02) << ua;
  }
  // The value map stays with the robot that fitted it: it is not in the wire body.
  auto body = core::FromCbor(offer->body);
  ASSERT_TRUE(body.ok());
  EXPECT_FALSE(body->contains("values"));
}

}  // namespace
}  // namespace rmx::transfer
