#include "transfer/value_map.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "unit/core/test_util.h"

namespace rmx::transfer {
namespace {

using Eigen::MatrixXd;
using Eigen::VectorXd;

// Shared instances whose own memberships are an exact affine image of the peer's in u = s^(1/8):
// u_a = 0.8 u_x + 0.1,  u_b = 0.5 u_x + 0.4 u_y.
PairedMemberships Affine(int n, uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(0.05, 0.95);
  PairedMemberships ev;
  ev.peer_names = {"x", "y", "z"};
  ev.own_names = {"a", "b"};
  ev.peer.resize(n, 3);
  ev.own.resize(n, 2);
  for (int i = 0; i < n; i++) {
    const double ux = u(rng), uy = u(rng);
    ev.peer.row(i) << std::pow(ux, 8), std::pow(uy, 8), u(rng);
    ev.own.row(i) << std::pow(0.8 * ux + 0.1, 8), std::pow(0.5 * ux + 0.4 * uy, 8);
  }
  return ev;
}

TEST(ValueMap, RecoversAnAffineRelationInTheTransformedSpaceAndCarriesValuesThroughIt) {
  const PairedMemberships ev = Affine(60, 1);
  ValueMapOptions o;
  o.ridge = 1e-9;
  auto m = FitValueMap(ev, {{"x", "a"}, {"y", "b"}}, o);
  ASSERT_TRUE(m.ok()) << m.status().ToString();
  EXPECT_EQ(m->peer, (std::vector<std::string>{"x", "y"}));
  EXPECT_EQ(m->own, (std::vector<std::string>{"a", "b"}));
  EXPECT_NEAR(m->weights(0, 0), 0.8, 1e-6);
  EXPECT_NEAR(m->weights(0, 2), 0.1, 1e-6);
  EXPECT_NEAR(m->weights(1, 0), 0.5, 1e-6);
  EXPECT_NEAR(m->weights(1, 1), 0.4, 1e-6);
  EXPECT_NEAR(m->weights(1, 2), 0.0, 1e-6);
  // Carried: in peer feature order x, y, z.
  const VectorXd out = m->Apply({"z", "y", "x"}, (VectorXd(3) << 0.3, std::pow(0.5, 8), std::pow(0.25, 8)).finished());
  EXPECT_NEAR(out[0], std::pow(0.8 * 0.25 + 0.1, 8), 1e-9);
  EXPECT_NEAR(out[1], std::pow(0.5 * 0.25 + 0.4 * 0.5, 8), 1e-9);
  // A missing input: nothing is carried.
  EXPECT_TRUE(m->Apply({"x", "y"}, (VectorXd(2) << 0.3, NAN).finished()).array().isNaN().all());
}

TEST(ValueMap, RefusesTooLittleEvidenceAndPairsItDoesNotHold) {
  const PairedMemberships ev = Affine(5, 2);
  EXPECT_TRUE(test::IsError(FitValueMap(ev, {{"x", "a"}, {"y", "b"}}), Code::kFailedPrecondition,
                            "5 complete shared instances, 6 needed"));
  EXPECT_TRUE(test::IsError(FitValueMap(Affine(40, 2), {{"w", "a"}}), Code::kInvalidArgument, "w -> a"));
}

}  // namespace
}  // namespace rmx::transfer
