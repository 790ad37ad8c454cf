// Rough spheres (system.dimension = 3) through the real executable: a run whose summary
// records the dimension, balances injection and dissipation, and has the same bits for any
// thread count; and the one-line refusals of what 3D does not have (exit 2).
#include <gtest/gtest.h>

#include <string>

#include "tests/e2e/cli_harness.hpp"

namespace roughgas::testing {
namespace {

constexpr const char* kSpheres = R"(
[system]
dimension = 3
N = 216
volume_fraction = 0.2
[collision]
r = 0.5
r_t = 1.0
[driving.rotational]
f_dr = 20.0
T_dr = 1.0
[run]
replicas = 4
seed = 3
equilibrate = 30
sample = 100
samples = 40
[observe]
bins = 60
bootstrap = 49
)";

TEST(SpheresCli, RunRecordsDimensionBalancesEnergyAndIsThreadInvariant) {
  ScratchDir d("spheres");
  const std::string scene = scene_file(d, kSpheres);
  const auto a = run_cli("run " + scene + " --quiet --threads 1 --out " + d / "t1");
  ASSERT_EQ(a.code, 0) << a.output;
  // A run of seconds gets no long-run warning (the estimate counts 3D cell crossings from
  // system.volume_fraction, not the absent area fraction).
  EXPECT_EQ(a.output.find("warning"), std::string::npos) << a.output;
  const auto b = run_cli("run " + scene + " --quiet --threads 2 --out " + d / "t2");
  ASSERT_EQ(b.code, 0) << b.output;
  const auto j = summary_without_timing(d / "t1");
  EXPECT_EQ(j, summary_without_timing(d / "t2"));
  EXPECT_EQ(j["dimension"], 3);
  EXPECT_EQ(j["scene"]["system"]["dimension"], 3);
  EXPECT_FALSE(j["scene"]["system"].contains("area_fraction"));
  const auto& o = j["observables"];
  // Each kick raises T_rot = I<omega^2>/3 by T_dr: injection per sphere (3/2) f_dr T_dr = 30.
  const double inj = o["injection_rate"]["value"], dis = o["dissipation_rate"]["value"];
  EXPECT_NEAR(inj / 30.0, 1.0, 0.05);
  EXPECT_NEAR(dis / inj, 1.0, 0.05);
  // R beside the 3D mean field's A/B (a few per cent apart at this r).
  const double R = o["R"]["value"], R_mf = j["theory"]["R"];
  EXPECT_NEAR(R / R_mf, 1.0, 0.1);
  // A 2D-only key in the written scene would make it unreadable: it reads back.
  const auto again = run_cli("theory " + d / "t1/scene.toml");
  EXPECT_EQ(again.code, 0) << again.output;
}

// Shards of a 3D ensemble, g(r) included, merge to the bits of the unsharded run; the summary's
// theory block and structure reference are those of spheres (Carnahan-Starling).
TEST(SpheresCli, ShardsMergeToTheUnshardedResult) {
  ScratchDir d("spheres-shards");
  const std::string scene = scene_file(d, std::string(kSpheres) + "structure = true\n");
  ASSERT_EQ(run_cli("run " + scene + " --quiet --threads 2 --out " + d / "all").code, 0);
  ASSERT_EQ(run_cli("run " + scene + " --quiet --replicas 0:1 --out " + d / "s0").code, 0);
  ASSERT_EQ(run_cli("run " + scene + " --quiet --replicas 1:4 --out " + d / "s1").code, 0);
  const auto m = run_cli("merge " + d / "merged" + " " + d / "s1" + " " + d / "s0");
  ASSERT_EQ(m.code, 0) << m.output;
  const auto j = summary_without_timing(d / "all");
  EXPECT_EQ(j, summary_without_timing(d / "merged"));
  EXPECT_EQ(read_text(d / "all/histograms.csv"), read_text(d / "merged/histograms.csv"));
  EXPECT_EQ(j["theory"]["dimension"], 3);
  const auto& ref = j["structure"]["reference"];
  // phi = 0.2: (1 - phi/2)/(1 - phi)^3 = 0.9/0.512.
  EXPECT_NEAR(ref["g_contact_carnahan_starling"].get<double>(), 0.9 / 0.512, 1e-12);
  EXPECT_FALSE(ref.contains("g_contact_henderson"));
  // g(2a) measured (every replica fed it): at r = 0.5 above the elastic g_CS (2.62 against
  // 1.76 here; the law against g_CS is tests/structure/test_spheres.cpp, elastic spheres).
  const double g = j["observables"]["g_contact"]["value"];
  EXPECT_GT(g, 0.9 / 0.512);
  EXPECT_FALSE(j["observables"].contains("S_k_min"));  // S(k) is 2D only
  const auto t = run_cli("theory " + scene);
  ASSERT_EQ(t.code, 0) << t.output;
  EXPECT_NE(t.output.find("\"dimension\": 3"), std::string::npos) << t.output;
}

struct Refusal {
  const char* set;
  const char* names;  // the key the message must name
};

TEST(SpheresCli, WhatThreeDimensionsLackIsRefusedInOneLine) {
  ScratchDir d("spheres-bad");
  const std::string scene = scene_file(d, kSpheres);
  for (const Refusal& r :
       {Refusal{"system.area_fraction=0.3", "system.volume_fraction"},
        Refusal{"observe.velocity_correlations=true", "observe.velocity_correlations"},
        Refusal{"run.target=S_k_min=0.1", "run.target"}, Refusal{"observe.msd=true", "observe.msd"},
        Refusal{"observe.snapshot=true", "observe.snapshot"},
        Refusal{"observe.trajectory=true", "observe.trajectory"},
        Refusal{"system.volume_fraction=0.5", "system.volume_fraction"},
        Refusal{"system.N=20", "system.N"}}) {
    SCOPED_TRACE(r.set);
    const auto out = run_cli("run " + scene + " --quiet --out " + d / "o --set " + r.set);
    EXPECT_EQ(out.code, 2) << out.output;
    EXPECT_NE(out.output.find(r.names), std::string::npos) << out.output;
    EXPECT_EQ(out.output.find('\n'), out.output.size() - 1) << out.output;  // one line
  }
  // And volume_fraction in a 2D scene names area_fraction.
  const auto two =
      run_cli("run " + std::string(ROUGHGAS_SOURCE_DIR) + "/scenes/demo.toml --quiet --out " +
              d / "o2" + " --set system.volume_fraction=0.2");
  EXPECT_EQ(two.code, 2);
  EXPECT_NE(two.output.find("system.area_fraction"), std::string::npos) << two.output;
}

}  // namespace
}  // namespace roughgas::testing
