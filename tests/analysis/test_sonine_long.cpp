// Label "long": smooth inelastic disks heated by white noise against the first Sonine
// approximation of van Noije & Ernst (Granular Matter 1, 57, 1998). Dilute (ν = 0.02) so that
// the Boltzmann (Enskog) theory applies, translational kicks ~30 per collision time so that
// they act as white noise, N = 256 so that the finite-N correction of the kurtosis matters.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <string>

#include "analysis/summarize.hpp"
#include "ensemble/ensemble.hpp"
#include "scene/parser.hpp"
#include "stats/moments.hpp"

namespace {

using namespace roughgas;

// a2 of the white-noise-driven smooth inelastic gas to first Sonine order, d dimensions.
double a2_van_noije_ernst(double r, double d) {
  return 16 * (1 - r) * (1 - 2 * r * r) /
         (73 + 56 * d - 24 * d * r - 105 * r + 30 * (1 - r) * r * r);
}

Scene white_noise_scene(double r) {
  auto scene = parse_scene_string(R"(
[system]
N = 256
area_fraction = 0.02
[collision]
r = )" + std::to_string(r) + R"(
r_t = -1.0
[driving.translational]
f_dr = 1.0
T_dr = 1.0
[run]
replicas = 16
seed = 17
equilibrate = 100
sample = 400
samples = 400
[observe]
histograms = ["v"]
snapshot = false
bootstrap = 200
)");
  // Mean field: T ∝ H^(2/3) and Ω ∝ √T. Pick H for T_tr = 1 and f_dr = 30 Ω there.
  const auto th = analysis::theory_for(scene).prediction.steady;
  const double omega1 = th.collision_rate / std::sqrt(th.T_tr);
  const double H = std::pow(th.T_tr, -1.5);  // f_dr T_dr for T_tr = 1
  scene.model.translational->f_dr = 30 * omega1;
  scene.model.translational->T_dr = H / scene.model.translational->f_dr;
  return scene;
}

// Law (kinetic theory, first Sonine order): a2 = K_v/3 - 1 of the white-noise-driven gas is
// van Noije & Ernst's, within 2σ, at r = 0.9 (a2 < 0) and r = 0.7 (a2 ≈ 0). r = 0.5 is run
// and printed for the table of docs/statistics.md (first Sonine order is less exact there).
TEST(SonineLong, WhiteNoiseDrivenSmoothDisksHaveTheVanNoijeErnstA2) {
  for (const double r : {0.9, 0.7, 0.5}) {
    const Scene scene = white_noise_scene(r);
    EnsembleOptions o;
    o.last = scene.run.replicas;
    o.threads = 2;
    const auto run = run_ensemble(scene, o);
    analysis::AnalysisOptions ao;
    ao.bootstrap_resamples = 200;
    ao.toys = 0;
    ao.threads = 2;
    const auto s = analysis::summarize(scene, run.results, ao);
    const auto* a2 = s.find("a2_v");
    const auto* K = s.find("kurtosis_v");
    const auto* rate = s.find("collision_rate");
    ASSERT_TRUE(a2 && a2->error && K && rate) << "r = " << r;
    const double expected = a2_van_noije_ernst(r, 2);
    std::printf(
        "r = %.1f: f_dr = %.4g (%.1f x collision rate %s), K_v = %s, a2_v = %s, van Noije-Ernst "
        "a2 = %.5f (K_v = %.4f), pull %.2f\n",
        r, scene.model.translational->f_dr, scene.model.translational->f_dr / rate->value,
        rate->text.c_str(), K->text.c_str(), a2->text.c_str(), expected, 3 * (1 + expected),
        (a2->value - expected) / *a2->error);
    stats::Moments pooled;
    for (const auto& rr : run.results) pooled.merge(rr.v_scaled);
    const double raw = pooled.kurtosis() / 3 - 1;
    const auto* a3 = s.find("a3_v");
    std::printf("  uncorrected a2_v = %.5f, pull %.2f; a3_v = %s\n", raw,
                (raw - expected) / *a2->error, a3 ? a3->text.c_str() : "none");
    if (r >= 0.7) {
      EXPECT_NEAR(a2->value, expected, 2 * *a2->error) << "r = " << r << ": " << a2->text;
    }
  }
}

}  // namespace
