// The goodness of fit beside every α: a run like the demo (millions of events) rejects the
// generalized normal, and its report, results.tex and console line say so.
#include <gtest/gtest.h>

#include <fstream>

#include <nlohmann/json.hpp>

#include "tests/e2e/cli_harness.hpp"

namespace {

using namespace roughgas::testing;

std::string slurp(const std::string& path) {
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// Law of large samples: a model that is not exact is rejected once the data are precise
// enough. The demo gas at 4 replicas (1.6·10⁶ velocity components) fails the toy test, and
// the report says in one sentence that α then depends on the fit range.
TEST(GoodnessOfFit, DemoLikeRunReportsThatTheGeneralizedNormalIsRejected) {
  ScratchDir d("gof");
  const auto r = run_cli(std::string("run ") + ROUGHGAS_SOURCE_DIR +
                         "/scenes/demo.toml --threads 2 --replicas 4 --set observe.bootstrap=50 "
                         "--set observe.snapshot=false --out " +
                         d.str());
  ASSERT_EQ(r.code, 0) << r.output;
  const auto s = nlohmann::json::parse(slurp(d / "summary.json"));
  const auto& fit = s["fits"]["v"]["default"];
  ASSERT_TRUE(fit.contains("p_value_toys"));
  EXPECT_LT(fit["p_value_toys"].get<double>(), 0.01);
  EXPECT_GT(fit["chi2_lambda"].get<double>() / fit["ndf"].get<double>(), 3.0);
  const std::string md = slurp(d / "report.md");
  const std::string sentence =
      "alpha_v: the generalized normal does not describe the data at this precision "
      "(χ²_λ/ndf = ";
  EXPECT_NE(md.find(sentence), std::string::npos) << md;
  EXPECT_NE(md.find("p \\< 0.01): α depends on the fit range (fitted over \\|x\\| ≤ 8σ)."),
            std::string::npos)
      << md;
  EXPECT_NE(md.find("| goodness of fit |"), std::string::npos) << md;
  EXPECT_NE(slurp(d / "results.tex").find("goodness of fit"), std::string::npos);
  EXPECT_NE(r.output.find("alpha_v: the generalized normal does not describe"), std::string::npos)
      << r.output;
  // a2 beside the kurtosis: a2 = K/3 - 1.
  const auto& o = s["observables"];
  EXPECT_NEAR(o["a2_v"]["value"].get<double>(), o["kurtosis_v"]["value"].get<double>() / 3 - 1,
              1e-12);
}

// Law: an elastic gas is Maxwellian (alpha = 2 exactly), so the toy test must not reject it.
// Its snapshots, a collision per particle apart, repeat most velocities: the counts are
// over-dispersed, and toys of independent samples rejected this gas at chi2_lambda/ndf = 0.94
// (p = 0 of 100 toys). The toys take the dispersion measured over the time blocks.
TEST(GoodnessOfFit, ElasticGasIsNotRejected) {
  ScratchDir d("gof-elastic");
  {
    std::ofstream scene(d / "elastic.toml");
    scene << "[system]\nN = 256\narea_fraction = 0.2\nq = 0.4\n"
             "[collision]\nr = 1.0\nr_t = -1.0\ntc = 0.0\n"
             "[run]\nreplicas = 4\nseed = 3\nequilibrate = 50\nsample = 200\nsamples = 200\n"
             "[observe]\nhistograms = [\"v\"]\nbins = 200\nbootstrap = 50\n";
  }
  const auto r = run_cli("run " + (d / "elastic.toml") + " --threads 2 --out " + (d / "out"));
  ASSERT_EQ(r.code, 0) << r.output;
  const auto s = nlohmann::json::parse(slurp(d / "out/summary.json"));
  const auto& fit = s["fits"]["v"]["default"];
  ASSERT_TRUE(fit.contains("p_value_toys"));
  EXPECT_GE(fit["p_value_toys"].get<double>(), 0.01);
  EXPECT_GT(fit["toys_dispersion"].get<double>(), 1.2);  // snapshots correlated
  EXPECT_NEAR(s["observables"]["alpha_v"]["value"].get<double>(), 2.0, 0.05);
  EXPECT_EQ(slurp(d / "out/report.md").find("does not describe the data"), std::string::npos);
}

}  // namespace
