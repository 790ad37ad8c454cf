// The mean field of rough spheres (dimension 3) against the laws it must obey: the
// published homogeneous-cooling ratio R = h + sqrt(1 + h^2), steady states that zero the
// right-hand sides, the ODE relaxing to them, and the smooth and perfectly rough limits.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <utility>
#include <vector>

#include "engine/model.hpp"
#include "theory/mean_field.hpp"

namespace rf = roughgas::theory;

namespace {

// Huthmann & Zippelius (1997); Luding, Huthmann, McNamara & Zippelius (1998); in the form of
// Santos, Kremer & dos Santos (arXiv:1009.6180): h = (1+q)^2 / (2 q (1+r_t)^2) [1 - r^2 -
// (1-q)/(1+q) (1 - r_t^2)].
double R_hcs_published(double r, double rt, double q) {
  const double h = (1 + q) * (1 + q) / (2 * q * (1 + rt) * (1 + rt)) *
                   (1 - r * r - (1 - q) / (1 + q) * (1 - rt * rt));
  return h + std::sqrt(1 + h * h);
}

// The right-hand sides of the 3D pair at (T_tr, T_rot).
std::pair<double, double> rhs(const rf::Coefficients& c, double T, double W, double H_dr,
                              double H_tr) {
  const double s = std::sqrt(T);
  return {c.G * (-c.A * T * s + c.B * s * W) + H_tr, c.G * (c.B * T * s - c.C * s * W) + H_dr};
}

}  // namespace

TEST(MeanField3D, HomogeneousCoolingRatioIsThePublishedOne) {
  for (double q : {0.4, 2.0 / 3.0, 0.1})
    for (double r : {0.0, 0.5, 0.9, 0.99})
      for (double rt : {-0.9, -0.5, 0.0, 0.5, 1.0}) {
        const auto c = rf::coefficients_3d(0.1, q, r, rt);
        const auto k = rf::cooling(c, 1.0);
        ASSERT_TRUE(k.exists && k.R) << r << " " << rt;
        EXPECT_NEAR(*k.R / R_hcs_published(r, rt, q), 1.0, 1e-12) << q << " " << r << " " << rt;
        // Haff: dT/dt = -G (A - B R) T^{3/2} gives tau = 2 / (G (A - B R) sqrt T0).
        EXPECT_NEAR(k.tau * c.G * (c.A - c.B * *k.R) / 2.0, 1.0, 1e-12);
      }
}

TEST(MeanField3D, CoefficientsHaveTheSphereForm) {
  const double q = 0.4, r = 0.1, rt = 1.0, phi = 0.2;
  const auto c = rf::coefficients_3d(phi, q, r, rt);
  const double eta = q / (1 + q);
  EXPECT_DOUBLE_EQ(c.eta, eta);
  EXPECT_DOUBLE_EQ(c.A, (1 - r * r) / 4 + eta * (1 - eta));
  EXPECT_DOUBLE_EQ(c.B, eta * eta / q);
  EXPECT_DOUBLE_EQ(c.C, eta / q * (1 - eta / q));
  // G sqrt(T) = (4/3) omega_E, omega_E = 4 n sigma^2 g sqrt(pi T) with n = 3 phi / (4 pi).
  const double g = (1 - phi / 2) / std::pow(1 - phi, 3);
  const double omega_E =
      4 * (3 * phi / (4 * std::numbers::pi)) * 4 * g * std::sqrt(std::numbers::pi);
  EXPECT_NEAR(c.G, 4.0 / 3.0 * omega_E, 1e-12);
  EXPECT_NEAR(roughgas::engine::enskog_rate_3d(phi, g, 1.0), omega_E, 1e-12);
  // Perfectly rough and elastic: equipartition (A = B = C) and Gamma = 0.
  const auto e = rf::coefficients_3d(phi, q, 1.0, 1.0);
  EXPECT_NEAR(e.A, e.B, 1e-15);
  EXPECT_NEAR(e.B, e.C, 1e-15);
  // Smooth: rotation decouples (B = C = 0).
  const auto s = rf::coefficients_3d(phi, q, 0.5, -1.0);
  EXPECT_EQ(s.B, 0.0);
  EXPECT_EQ(s.C, 0.0);
}

// Steady states zero both right-hand sides: spin driving (R = A/B), translational driving
// (R = B/C), both; and the ODE pair relaxes to them.
TEST(MeanField3D, SteadyStatesZeroTheRateEquationsAndAttractTheOde) {
  const auto c = rf::coefficients_3d(0.1, 0.4, 0.1, 1.0);
  for (auto [H_dr, H_tr] : std::vector<std::pair<double, double>>{{100, 0}, {0, 10}, {50, 5}}) {
    const auto s = rf::steady_state(c, H_dr, H_tr);
    ASSERT_TRUE(s.exists) << s.reason;
    const auto [a, b] = rhs(c, s.T_tr, s.T_rot, H_dr, H_tr);
    EXPECT_NEAR(a / (H_dr + H_tr), 0.0, 1e-12);
    EXPECT_NEAR(b / (H_dr + H_tr), 0.0, 1e-12);
    if (H_tr == 0) {
      EXPECT_NEAR(s.R, c.A / c.B, 1e-12);
    }
    if (H_dr == 0) {
      EXPECT_NEAR(s.R, c.B / c.C, 1e-12);
    }
    EXPECT_NEAR(s.collision_rate, 0.75 * c.G * std::sqrt(s.T_tr), 1e-12 * s.collision_rate);
    const std::vector<double> times{0.0, 200.0};
    const auto tr = rf::integrate(c, H_dr, 1.0, 1.0, times, {}, H_tr);
    ASSERT_TRUE(tr.ok) << tr.message;
    EXPECT_NEAR(tr.T_tr.back() / s.T_tr, 1.0, 1e-6);
    EXPECT_NEAR(tr.T_rot.back() / s.T_rot, 1.0, 1e-6);
  }
  // The ODE's free cooling keeps the HCS ratio.
  const auto k = rf::cooling(c, 1.0);
  const std::vector<double> times{0.0, 3 * k.tau};
  const auto tr = rf::integrate(c, 0.0, 1.0, *k.R, times);
  ASSERT_TRUE(tr.ok);
  EXPECT_NEAR(tr.T_rot.back() / tr.T_tr.back() / *k.R, 1.0, 1e-8);
  EXPECT_NEAR(tr.T_tr.back() * 16.0, 1.0, 1e-8);  // Haff at t = 3 tau: 1/(1+3)^2
}

TEST(MeanField3D, PredictDispatchesOnTheDimension) {
  rf::Inputs in;
  in.dimension = 3;
  in.nu = 0.2;
  in.q = 0.4;
  in.r = 0.5;
  in.r_t = 0.5;
  in.H_dr = 10;
  const auto p = rf::predict(in);
  EXPECT_EQ(p.c.dimension, 3);
  EXPECT_DOUBLE_EQ(p.c.A, rf::coefficients_3d(0.2, 0.4, 0.5, 0.5).A);
  // phi beyond close packing of spheres is refused; 0.8 is a valid 2D area fraction.
  in.nu = 0.8;
  EXPECT_THROW(rf::predict(in), std::invalid_argument);
}
