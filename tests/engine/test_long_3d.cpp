// Long checks of rough spheres (label long): Enskog-Carnahan-Starling rate and Maxwell at
// phi = 0.1 and 0.3; homogeneous cooling at phi = 0.05, r = 0.9: Haff's law and the ratio R
// against the 3D mean field at r_t = 0, 0.5, 1 (docs/physics.md, "Three dimensions").
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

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
// R_HCS, both from the mean field (Maxwellian, molecular chaos). Deviations of a few per cent
// are expected (velocity correlations and non-Gaussian tails); the bounds say how far.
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
    double worst_T = 0, worst_R = 0;
    for (int seed = 1; seed <= 2; ++seed) {
      Simulation s(m, static_cast<std::uint64_t>(seed), 0);
      for (double frac : {0.25, 0.5, 1.0, 2.0}) {
        s.advance(frac * tau);
        const double haff = 1.0 / std::pow(1 + frac, 2);
        const double Rm = s.T_rot() / s.T_tr();
        std::printf("r_t %.1f seed %d t/tau %.2f (%.1f coll/sphere): T_tr/Haff %.4f, R %.4f "
                    "R_HCS %.4f (ratio %.4f)\n",
                    rt, seed, frac, 2.0 * s.counters().collisions / m.N, s.T_tr() / haff, Rm, R,
                    Rm / R);
        worst_T = std::max(worst_T, std::abs(s.T_tr() / haff - 1));
        worst_R = std::max(worst_R, std::abs(Rm / R - 1));
      }
    }
    std::printf("r_t %.1f: worst |T_tr/Haff - 1| %.4f, worst |R/R_HCS - 1| %.4f\n", rt, worst_T,
                worst_R);
    EXPECT_LT(worst_T, 0.05);
    EXPECT_LT(worst_R, 0.06);
  }
}
