// The binary collision rule against its defining laws (docs/physics.md).
#include <gtest/gtest.h>

#include <cmath>
#include <tuple>

#include "engine/collision_rule.hpp"

using roughgas::engine::collide;
using roughgas::engine::CollisionCoeffs;

namespace {

struct Pair {
  double x1, y1, vx1, vy1, w1, x2, y2, vx2, vy2, w2;
};

double energy(const Pair& p, double q) {
  return 0.5 * (p.vx1 * p.vx1 + p.vy1 * p.vy1 + p.vx2 * p.vx2 + p.vy2 * p.vy2) +
         0.5 * q * (p.w1 * p.w1 + p.w2 * p.w2);
}
// Orbital angular momentum about the origin plus spin (I = q).
double angular(const Pair& p, double q) {
  return p.x1 * p.vy1 - p.y1 * p.vx1 + p.x2 * p.vy2 - p.y2 * p.vx2 + q * (p.w1 + p.w2);
}

class CollisionRule : public ::testing::TestWithParam<std::tuple<double, double>> {};

TEST_P(CollisionRule, ConservesAndRestitutes) {
  const auto [r, rt] = GetParam();
  const double q = 0.4;
  const CollisionCoeffs c = CollisionCoeffs::make(r, rt, q);
  for (int k = 0; k < 50; ++k) {
    // Contact at distance exactly 2 along an angle; deterministic spread of velocities.
    const double a = 0.37 * k, s = std::sin(a), co = std::cos(a);
    Pair p{3.0 + 2.0 * co,
           -1.0 + 2.0 * s,
           -1.3 * co + 0.2 * std::sin(3 * a),
           -1.3 * s + 0.5 * std::cos(5 * a),
           0.7 * std::sin(7 * a),
           3.0,
           -1.0,
           0.4 * std::cos(2 * a),
           -0.3,
           -1.1 * std::cos(11 * a)};
    const double nx = co, ny = s;  // (r1 - r2)/2
    const double un = (p.vx1 - p.vx2) * nx + (p.vy1 - p.vy2) * ny;
    if (un >= 0) continue;
    const double gt = -(p.vx1 - p.vx2) * ny + (p.vy1 - p.vy2) * nx - (p.w1 + p.w2);
    const double px = p.vx1 + p.vx2, py = p.vy1 + p.vy2;
    const double E0 = energy(p, q), L0 = angular(p, q);
    const double lost = collide<true>(c, nx, ny, p.vx1, p.vy1, p.w1, p.vx2, p.vy2, p.w2);
    const double un2 = (p.vx1 - p.vx2) * nx + (p.vy1 - p.vy2) * ny;
    const double gt2 = -(p.vx1 - p.vx2) * ny + (p.vy1 - p.vy2) * nx - (p.w1 + p.w2);
    EXPECT_NEAR(p.vx1 + p.vx2, px, 1e-14);
    EXPECT_NEAR(p.vy1 + p.vy2, py, 1e-14);
    EXPECT_NEAR(angular(p, q), L0, 1e-13);
    EXPECT_NEAR(un2, -r * un, 1e-14);
    EXPECT_NEAR(gt2, -rt * gt, 1e-14);
    const double dE = -0.25 * (1 - r * r) * un * un - 0.25 * q / (1 + q) * (1 - rt * rt) * gt * gt;
    EXPECT_NEAR(energy(p, q) - E0, dE, 1e-13);
    EXPECT_NEAR(lost, -dE, 1e-14);
    EXPECT_GE(lost, 0.0);
  }
}

INSTANTIATE_TEST_SUITE_P(RAndRt, CollisionRule,
                         ::testing::Combine(::testing::Values(0.0, 0.1, 0.5, 0.9, 1.0),
                                            ::testing::Values(-1.0, -0.5, 0.0, 0.4, 1.0)));

TEST(CollisionRule, SmoothPathNeverTouchesSpin) {
  const CollisionCoeffs c = CollisionCoeffs::make(0.5, -1.0, 0.4);
  double vx1 = -1, vy1 = 0.3, vx2 = 0.5, vy2 = -0.2;
  double w1 = std::nan(""), w2 = std::nan("");  // would poison the result if read
  const double lost = collide<false>(c, 1.0, 0.0, vx1, vy1, w1, vx2, vy2, w2);
  EXPECT_TRUE(std::isnan(w1) && std::isnan(w2));
  EXPECT_DOUBLE_EQ(vx1 - vx2, 0.5 * 1.5);  // u_n' = -r u_n, u_n = -1.5
  EXPECT_DOUBLE_EQ(vy1, 0.3);
  EXPECT_DOUBLE_EQ(lost, 0.25 * (1 - 0.25) * 1.5 * 1.5);
}

TEST(CollisionRule, TcVariantIsElasticInNormalDirection) {
  const CollisionCoeffs c = CollisionCoeffs::make(1e-4, 1.0, 0.4).elastic_normal();
  double vx1 = -1, vy1 = 0.3, w1 = 0.2, vx2 = 0.5, vy2 = -0.2, w2 = -0.1;
  const double gt = -(vy1 - vy2) * 0.0 + (vy1 - vy2) * 1.0 - (w1 + w2);
  collide<true>(c, 1.0, 0.0, vx1, vy1, w1, vx2, vy2, w2);
  EXPECT_NEAR(vx1 - vx2, 1.5, 1e-15);
  EXPECT_NEAR((vy1 - vy2) - (w1 + w2), -gt, 1e-15);
}

}  // namespace
