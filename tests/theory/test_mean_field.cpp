#include "theory/mean_field.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>
#include <vector>

#include "engine/model.hpp"

namespace rf = roughgas::theory;

namespace {

constexpr double kNu = 0.34;
constexpr double kQ = 0.4;

// Every number of a prediction is finite (the contract forbids NaN and infinity).
void expect_all_finite(const rf::TheoryPrediction& p) {
  for (double v : {p.c.eta, p.c.A, p.c.B, p.c.C, p.c.G, p.c.Gamma, p.steady.T_tr, p.steady.T_rot,
                   p.steady.R, p.steady.collision_rate, p.cooling.tau, p.cooling.T_tr0}) {
    EXPECT_TRUE(std::isfinite(v));
  }
  if (p.cooling.R) {
    EXPECT_TRUE(std::isfinite(*p.cooling.R));
  }
  if (!p.steady.exists) {
    EXPECT_FALSE(p.steady.reason.empty());
    EXPECT_EQ(p.steady.T_tr, 0.0);
    EXPECT_EQ(p.steady.T_rot, 0.0);
    EXPECT_EQ(p.steady.R, 0.0);
    EXPECT_EQ(p.steady.collision_rate, 0.0);
  }
  if (!p.cooling.exists) {
    EXPECT_FALSE(p.cooling.reason.empty());
    EXPECT_FALSE(p.cooling.R.has_value());
    EXPECT_EQ(p.cooling.tau, 0.0);
  }
}

}  // namespace

TEST(MeanField, HendersonAndG) {
  EXPECT_NEAR(roughgas::engine::henderson_g(kNu), 1.954201, 5e-7);  // the one definition
  const auto c = rf::coefficients(kNu, kQ, 0.1, 1.0);
  EXPECT_NEAR(c.G, 2.9989, 5e-5);
  // omega_E = 1.4995 sqrt(T_tr) = G sqrt(T_tr)/2.
  const auto s = rf::steady_state(c, 1.0);
  ASSERT_TRUE(s.exists);
  EXPECT_NEAR(s.collision_rate / std::sqrt(s.T_tr), 1.4995, 5e-5);
  EXPECT_DOUBLE_EQ(s.collision_rate, c.G * std::sqrt(s.T_tr) / 2.0);
}

TEST(MeanField, ReferenceTableRoughVsR) {
  // docs/physics.md: R = A/B and T_rot/T_rot(r = 0, r_t = 1) at fixed H_dr, r_t = 1.
  struct Row {
    double r, R, ratio;
  };
  const std::vector<Row> rows = {{0.99, 1.0488, 4.1395}, {0.9, 1.4655, 1.2853},
                                 {0.7, 2.2495, 1.0215},  {0.5, 2.8375, 0.9963},
                                 {0.3, 3.2295, 0.9968},  {0.1, 3.4255, 0.9996},
                                 {0.01, 3.4498, 1.0000}, {1e-4, 3.4500, 1.0000}};
  const double H = 2.5;
  const auto ref = rf::predict({.nu = kNu, .q = kQ, .r = 0.0, .r_t = 1.0, .H_dr = H});
  ASSERT_TRUE(ref.steady.exists);
  for (const Row& row : rows) {
    const auto p = rf::predict({.nu = kNu, .q = kQ, .r = row.r, .r_t = 1.0, .H_dr = H});
    ASSERT_TRUE(p.steady.exists) << row.r;
    EXPECT_NEAR(p.steady.R, row.R, 5.01e-5) << "r = " << row.r;
    EXPECT_NEAR(p.steady.T_rot / ref.steady.T_rot, row.ratio, 5.01e-5) << "r = " << row.r;
    // Closed form at r_t = 1.
    EXPECT_NEAR(p.steady.R, 1.0 + (1.0 - row.r * row.r) * 1.4 * 1.4 / 0.8, 1e-12);
    expect_all_finite(p);
  }
}

TEST(MeanField, ReferenceTableRVsRt) {
  struct Row {
    double r_t, R, tol;
  };
  const std::vector<Row> rows = {{-0.8, 256.15, 5e-3}, {-0.5, 44.008, 5e-4}, {0.0, 12.102, 5e-4},
                                 {0.4, 6.550, 5e-4},   {0.8, 4.150, 5e-4},   {1.0, 3.4255, 5e-5}};
  for (const Row& row : rows) {
    const auto p = rf::predict({.nu = kNu, .q = kQ, .r = 0.1, .r_t = row.r_t, .H_dr = 1.0});
    ASSERT_TRUE(p.steady.exists) << row.r_t;
    EXPECT_NEAR(p.steady.R, row.R, row.tol * 1.001) << "r_t = " << row.r_t;
    expect_all_finite(p);
  }
  // r_t = -1: R = infinity in the table: no steady state.
  const auto p = rf::predict({.nu = kNu, .q = kQ, .r = 0.1, .r_t = -1.0, .H_dr = 1.0});
  EXPECT_FALSE(p.steady.exists);
}

TEST(MeanField, ClosedFormIsTheOdeLongTimeLimit) {
  for (double r_t : {-0.5, 0.4, 1.0}) {
    for (double r : {0.1, 0.7}) {
      const auto c = rf::coefficients(kNu, kQ, r, r_t);
      const double H = 1.7;
      const auto s = rf::steady_state(c, H);
      ASSERT_TRUE(s.exists);
      const std::vector<double> times = {1.0, 10.0, 3000.0, 6000.0};
      for (auto start : {std::pair{1e-3, 1e-3}, std::pair{5.0, 0.0}, std::pair{0.2, 30.0}}) {
        const auto tr = rf::integrate(c, H, start.first, start.second, times);
        ASSERT_TRUE(tr.ok) << tr.message;
        ASSERT_EQ(tr.t.size(), times.size());
        EXPECT_NEAR(tr.T_tr.back() / s.T_tr, 1.0, 1e-7) << r << " " << r_t;
        EXPECT_NEAR(tr.T_rot.back() / s.T_rot, 1.0, 1e-7) << r << " " << r_t;
      }
    }
  }
}

TEST(MeanField, HaffLawFromTheHomogeneousCoolingState) {
  for (double r_t : {-0.5, 0.0, 1.0}) {
    const auto c = rf::coefficients(kNu, kQ, 0.5, r_t);
    const double T0 = 2.0;
    const auto k = rf::cooling(c, T0);
    ASSERT_TRUE(k.exists) << k.reason;
    ASSERT_TRUE(k.R.has_value());
    const std::vector<double> times = {0.0, 0.5 * k.tau, k.tau, 10.0 * k.tau, 100.0 * k.tau};
    const auto tr = rf::integrate(c, 0.0, T0, *k.R * T0, times);
    ASSERT_TRUE(tr.ok) << tr.message;
    for (std::size_t i = 0; i < times.size(); ++i) {
      const double haff = T0 / std::pow(1.0 + times[i] / k.tau, 2.0);
      EXPECT_NEAR(tr.T_tr[i] / haff, 1.0, 1e-7) << "t = " << times[i];
      EXPECT_NEAR(tr.T_rot[i] / tr.T_tr[i], *k.R, 1e-6 * *k.R);
    }
  }
}

TEST(MeanField, SmoothLimitRotationDecouples) {
  const double H = 0.8;
  const auto p = rf::predict({.nu = kNu, .q = kQ, .r = 0.3, .r_t = -1.0, .H_dr = H, .T_tr0 = 1.5});
  EXPECT_EQ(p.c.B, 0.0);
  EXPECT_EQ(p.c.C, 0.0);
  EXPECT_EQ(p.c.Gamma, 0.0);
  EXPECT_FALSE(p.steady.exists);
  EXPECT_EQ(p.steady.reason, "rotation decouples (r_t = -1): T_rot grows linearly, T_tr cools");
  // Cooling: T_tr follows Haff exactly, T_rot is frozen; no finite HCS ratio.
  ASSERT_TRUE(p.cooling.exists);
  EXPECT_FALSE(p.cooling.R.has_value());
  EXPECT_FALSE(p.cooling.note.empty());
  EXPECT_NEAR(p.cooling.tau, 2.0 / (p.c.G * p.c.A * std::sqrt(1.5)), 1e-12);
  expect_all_finite(p);

  const std::vector<double> times = {p.cooling.tau, 7.0 * p.cooling.tau};
  const auto driven = rf::integrate(p.c, H, 1.5, 0.25, times);
  ASSERT_TRUE(driven.ok);
  for (std::size_t i = 0; i < times.size(); ++i) {
    EXPECT_NEAR(driven.T_rot[i], 0.25 + H * times[i], 1e-9 * (1 + H * times[i]));
    EXPECT_NEAR(driven.T_tr[i] / (1.5 / std::pow(1 + times[i] / p.cooling.tau, 2)), 1.0, 1e-7);
  }
  const auto free = rf::integrate(p.c, 0.0, 1.5, 0.25, times);
  ASSERT_TRUE(free.ok);
  EXPECT_NEAR(free.T_rot.back(), 0.25, 1e-12);
}

TEST(MeanField, ElasticRoughHasNoSteadyStateAndNoCooling) {
  const double H = 1.2;
  const auto p = rf::predict({.nu = kNu, .q = kQ, .r = 1.0, .r_t = 1.0, .H_dr = H});
  EXPECT_NEAR(p.c.Gamma, 0.0, 1e-15);
  EXPECT_FALSE(p.steady.exists);
  EXPECT_NE(p.steady.reason.find("r = 1, r_t = 1"), std::string::npos);
  EXPECT_FALSE(p.cooling.exists);
  EXPECT_NE(p.cooling.reason.find("does not cool"), std::string::npos);
  expect_all_finite(p);
  // Nothing dissipates: both temperatures grow as H t / 3.
  const std::vector<double> times = {2000.0};
  const auto tr = rf::integrate(p.c, H, 0.01, 0.01, times);
  ASSERT_TRUE(tr.ok);
  EXPECT_NEAR(tr.T_tr[0] / (H * 2000.0 / 3.0), 1.0, 1e-3);
  EXPECT_NEAR(tr.T_rot[0] / (H * 2000.0 / 3.0), 1.0, 1e-3);
  // Smooth elastic disks: neither.
  const auto s = rf::predict({.nu = kNu, .q = kQ, .r = 1.0, .r_t = -1.0, .H_dr = H});
  EXPECT_FALSE(s.steady.exists);
  EXPECT_FALSE(s.cooling.exists);
  expect_all_finite(s);
}

TEST(MeanField, UndrivenHasNoSteadyStateButCools) {
  const auto p = rf::predict({.nu = kNu, .q = kQ, .r = 0.1, .r_t = 1.0, .H_dr = 0.0});
  EXPECT_FALSE(p.steady.exists);
  EXPECT_NE(p.steady.reason.find("undriven"), std::string::npos);
  ASSERT_TRUE(p.cooling.exists);
  ASSERT_TRUE(p.cooling.R.has_value());
  EXPECT_GT(p.cooling.tau, 0.0);
  expect_all_finite(p);
}

TEST(MeanField, NearSingularParametersStayFinite) {
  for (double r_t : {-1.0 + 1e-12, -1.0 + 1e-6, 1.0 - 1e-12}) {
    for (double r : {0.0, 1.0 - 1e-12, 1.0}) {
      const auto p = rf::predict({.nu = kNu, .q = kQ, .r = r, .r_t = r_t, .H_dr = 1.0});
      expect_all_finite(p);
    }
  }
}

TEST(MeanField, RejectsInvalidInput) {
  EXPECT_THROW(rf::coefficients(0.0, kQ, 0.1, 1.0), std::invalid_argument);
  EXPECT_THROW(rf::coefficients(0.95, kQ, 0.1, 1.0), std::invalid_argument);
  EXPECT_THROW(rf::coefficients(kNu, 0.0, 0.1, 1.0), std::invalid_argument);
  EXPECT_THROW(rf::coefficients(kNu, kQ, 1.1, 1.0), std::invalid_argument);
  EXPECT_THROW(rf::coefficients(kNu, kQ, 0.1, -1.5), std::invalid_argument);
  EXPECT_THROW(rf::coefficients(kNu, kQ, std::nan(""), 1.0), std::invalid_argument);
  const auto c = rf::coefficients(kNu, kQ, 0.1, 1.0);
  EXPECT_THROW(rf::steady_state(c, -1.0), std::invalid_argument);
  EXPECT_THROW(rf::cooling(c, 0.0), std::invalid_argument);
  const std::vector<double> bad = {2.0, 1.0};
  EXPECT_THROW(rf::integrate(c, 1.0, 1.0, 1.0, bad), std::invalid_argument);
}

TEST(MeanField, OdeReportsGslFailureWithoutAborting) {
  const auto c = rf::coefficients(kNu, kQ, 0.1, 1.0);
  rf::OdeOptions o;
  o.max_steps = 3;
  const std::vector<double> times = {1e4};
  const auto tr = rf::integrate(c, 1.0, 1.0, 1.0, times, o);
  EXPECT_FALSE(tr.ok);
  EXPECT_FALSE(tr.message.empty());
  EXPECT_TRUE(tr.t.empty());
}

// The right-hand sides of the mean-field ODE pair, written out here independently.
namespace {
std::pair<double, double> rates(const rf::Coefficients& c, double H_rot, double H_tr, double T_tr,
                                double T_rot) {
  const double s = std::sqrt(T_tr);
  return {c.G * (-c.A * T_tr * s + c.B * s * T_rot) + H_tr,
          2.0 * c.G * (c.B * T_tr * s - c.C * s * T_rot) + H_rot};
}
}  // namespace

TEST(MeanField, TranslationalDrivingAloneGivesRatioBOverC) {
  // R = B/C: 1 at r_t = 1 for any r; 0.4 at r = 0.5, r_t = 0.4.
  for (double r : {0.1, 0.5, 0.9}) {
    const auto p = rf::predict(
        {.nu = kNu, .q = kQ, .r = r, .r_t = 1.0, .H_dr = 0.0, .H_tr = 100.0, .T_tr0 = 1.0});
    ASSERT_TRUE(p.steady.exists) << p.steady.reason;
    EXPECT_NEAR(p.steady.R, 1.0, 1e-12);
  }
  const auto p = rf::predict(
      {.nu = kNu, .q = kQ, .r = 0.5, .r_t = 0.4, .H_dr = 0.0, .H_tr = 100.0, .T_tr0 = 1.0});
  ASSERT_TRUE(p.steady.exists);
  EXPECT_NEAR(p.steady.R, 0.4, 1e-12);
  // T_tr^{3/2} = H_tr / (G (A - B^2/C)), and the state is a fixed point of the ODE pair.
  const auto& c = p.c;
  EXPECT_NEAR(std::pow(p.steady.T_tr, 1.5), 100.0 / (c.G * (c.A - c.B * c.B / c.C)),
              1e-10 * std::pow(p.steady.T_tr, 1.5));
  const auto [dtr, drot] = rates(c, 0.0, 100.0, p.steady.T_tr, p.steady.T_rot);
  EXPECT_NEAR(dtr, 0.0, 1e-9 * 100.0);
  EXPECT_NEAR(drot, 0.0, 1e-9 * 100.0);
  EXPECT_NEAR(p.steady.collision_rate, c.G * std::sqrt(p.steady.T_tr) / 2.0, 1e-12);
}

TEST(MeanField, BothDrivesSteadyStateIsTheFixedPointAndTheOdeLimit) {
  for (const auto& [r, r_t] : {std::pair{0.1, 1.0}, {0.5, 0.4}, {0.9, -0.5}}) {
    const double H_rot = 60.0, H_tr = 40.0;
    const auto p = rf::predict(
        {.nu = kNu, .q = kQ, .r = r, .r_t = r_t, .H_dr = H_rot, .H_tr = H_tr, .T_tr0 = 1.0});
    ASSERT_TRUE(p.steady.exists) << p.steady.reason;
    const auto [dtr, drot] = rates(p.c, H_rot, H_tr, p.steady.T_tr, p.steady.T_rot);
    EXPECT_NEAR(dtr, 0.0, 1e-9 * (H_rot + H_tr));
    EXPECT_NEAR(drot, 0.0, 1e-9 * (H_rot + H_tr));
    // The integrated ODE relaxes to it from far away.
    const std::vector<double> times = {0.0, 200.0};
    const auto tr = rf::integrate(p.c, H_rot, 0.5, 0.5, times, {}, H_tr);
    ASSERT_TRUE(tr.ok) << tr.message;
    EXPECT_NEAR(tr.T_tr.back(), p.steady.T_tr, 1e-6 * p.steady.T_tr);
    EXPECT_NEAR(tr.T_rot.back(), p.steady.T_rot, 1e-6 * p.steady.T_rot);
    expect_all_finite(p);
  }
  // Spin driving alone is unchanged by the translational branch.
  const auto a = rf::predict({.nu = kNu, .q = kQ, .r = 0.1, .r_t = 1.0, .H_dr = 100.0});
  const auto b = rf::predict(
      {.nu = kNu, .q = kQ, .r = 0.1, .r_t = 1.0, .H_dr = 100.0, .H_tr = 0.0, .T_tr0 = 1.0});
  EXPECT_EQ(a.steady.T_tr, b.steady.T_tr);
  EXPECT_EQ(a.steady.R, 3.4254999999999995);
}

TEST(MeanField, TranslationalSingularLimits) {
  // Elastic rough: nothing dissipates, no steady state.
  auto p = rf::predict(
      {.nu = kNu, .q = kQ, .r = 1.0, .r_t = 1.0, .H_dr = 0.0, .H_tr = 10.0, .T_tr0 = 1.0});
  EXPECT_FALSE(p.steady.exists);
  expect_all_finite(p);
  // Smooth inelastic disks driven translationally: Haff balance T_tr = (H_tr/(G A))^{2/3}.
  p = rf::predict(
      {.nu = kNu, .q = kQ, .r = 0.5, .r_t = -1.0, .H_dr = 0.0, .H_tr = 10.0, .T_tr0 = 1.0});
  ASSERT_TRUE(p.steady.exists) << p.steady.reason;
  EXPECT_NEAR(p.steady.T_tr, std::cbrt(std::pow(10.0 / (p.c.G * (1 - 0.25) / 4.0), 2.0)), 1e-12);
  expect_all_finite(p);
  // Smooth with spin driving: rotation decouples and grows.
  p = rf::predict(
      {.nu = kNu, .q = kQ, .r = 0.5, .r_t = -1.0, .H_dr = 5.0, .H_tr = 10.0, .T_tr0 = 1.0});
  EXPECT_FALSE(p.steady.exists);
  expect_all_finite(p);
}
