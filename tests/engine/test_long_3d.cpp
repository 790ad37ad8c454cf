// Long checks of rough spheres (label long): Enskog-Carnahan-Starling rate and Maxwell at
// phi = 0.1 and 0.3; homogeneous cooling at phi = 0.05, r = 0.9: Haff's law and the ratio R
// against the 3D mean field at r_t = 0, 0.5, 1 (docs/physics.md, "Three dimensions").
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <utility>
#include <vector>

#include "engine/simulation.hpp"
#include "physics_laws.hpp"
#include "spheres_elastic.hpp"

using namespace roughgas::engine;

TEST(SpheresLong, ElasticSmoothEnskogCarnahanStarlingAndMaxwell) {
  for (double phi : {0.1, 0.3}) {
    const auto r = spheres::spheres_elastic(phi, 4000, 20, 200000);
    EXPECT_NEAR(r.rate / r.enskog, 1.0, 0.005 + 2 * r.rate_err / r.enskog);
    EXPECT_NEAR(r.K, 3.0, 3 * r.K_sd);
    EXPECT_LT(r.drift, 1e-10);
  }
}

// Free cooling from T_rot/T_tr = R_HCS: T_tr against Haff's T0/(1 + t/tau)^2 and R against
// R_HCS, both from the mean field (Maxwellian, molecular chaos), averaged over 12 instants in
// [0.25, 1.5] tau and 4 replicas (one instant of N = 4000 spheres scatters R by a few per
// cent). Deviations of a few per cent are expected from the mean field's assumptions; the
// bounds say how far they may go (measured values: docs/physics.md, "Three dimensions").
TEST(SpheresLong, HomogeneousCoolingFollowsHaffAndTheMeanFieldRatio) {
  for (double rt : {0.0, 0.5, 1.0}) {
    Model m;
    m.dimension = 3;
    m.N = 4000;
    m.volume_fraction = 0.05;
    m.r = 0.9;
    m.r_t = rt;
    const laws3::MeanField mf(m.r, m.r_t, m.q, m.volume_fraction);
    const double R = laws3::MeanField::R_hcs(m.r, m.r_t, m.q);
    m.T_tr0 = 1.0;
    m.T_rot0 = R;
    const double tau = 1.0 / mf.inv_tau(1.0, R);
    const int seeds = 4, instants = 12;
    std::vector<double> haff_seed, R_seed;
    for (int seed = 1; seed <= seeds; ++seed) {
      Simulation s(m, static_cast<std::uint64_t>(seed), 0);
      double h = 0, q = 0;
      for (int k = 0; k < instants; ++k) {
        const double frac = 0.25 + 1.25 * k / (instants - 1.0);
        s.advance(frac * tau);
        h += s.T_tr() * std::pow(1 + frac, 2) / instants;
        q += s.T_rot() / s.T_tr() / R / instants;
      }
      haff_seed.push_back(h);
      R_seed.push_back(q);
    }
    auto mean_sem = [&](const std::vector<double>& v) {
      double m0 = 0, s2 = 0;
      for (double x : v) m0 += x / v.size();
      for (double x : v) s2 += (x - m0) * (x - m0);
      return std::pair{m0, std::sqrt(s2 / (v.size() - 1) / v.size())};
    };
    const auto [h, he] = mean_sem(haff_seed);
    const auto [q, qe] = mean_sem(R_seed);
    std::printf("r_t %.1f: T_tr/Haff %.4f +- %.4f; R/R_HCS %.4f +- %.4f (R_HCS %.4f)\n", rt, h, he,
                q, qe, R);
    EXPECT_NEAR(h, 1.0, 0.02);
    EXPECT_NEAR(q, 1.0, 0.04);
  }
}
