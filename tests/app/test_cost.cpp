// `roughgas cost`: its budgets and its --target, through the real executable where it runs.
#include <gtest/gtest.h>

#include <filesystem>
#include <nlohmann/json.hpp>
#include <set>
#include <string>
#include <utility>

#include "app/cost.hpp"
#include "tests/e2e/cli_harness.hpp"

namespace roughgas::testing {
namespace {

using nlohmann::json;

// The power law error ∝ cost^b is fitted over the budgets: a budget run twice is one point
// counted twice. For any scene size the five budgets are distinct, each at least twice the
// sampled collisions of the one before, never more replicas or span than the scene, and the
// largest is the scene itself.
TEST(CostBudgets, AreDistinctAndDoubleTheSampledCollisionsForAnyReplicaCount) {
  for (int replicas : {1, 2, 3, 4, 5, 8, 16, 64}) {
    const double sample = 1000;
    const auto b = app::cost_budgets(replicas, sample);
    ASSERT_EQ(b.size(), 5u) << replicas;
    std::set<std::pair<int, double>> distinct(b.begin(), b.end());
    EXPECT_EQ(distinct.size(), b.size()) << replicas << " replicas repeat a budget";
    EXPECT_EQ(b.back(), (std::pair<int, double>{replicas, sample}));
    for (std::size_t i = 1; i < b.size(); ++i) {
      const double before = b[i - 1].first * b[i - 1].second, now = b[i].first * b[i].second;
      EXPECT_GE(now, 2 * before * (1 - 1e-12)) << replicas << " replicas, level " << i;
      EXPECT_LE(b[i].first, replicas);
      EXPECT_GE(b[i - 1].first, std::min(2, replicas));  // a standard error needs 2
    }
  }
  // The scene's own 16 replicas: R/4 × S/4 up to R × S, replicas and span alternately.
  EXPECT_EQ(app::cost_budgets(16, 1000), (std::vector<std::pair<int, double>>{
                                             {4, 250}, {8, 250}, {8, 500}, {16, 500}, {16, 1000}}));
}

const std::string kScene = R"(
[system]
N = 64
area_fraction = 0.34
[collision]
r = 0.5
r_t = 1.0
[driving.rotational]
f_dr = 20.0
T_dr = 1.0
[run]
replicas = 4
seed = 3
equilibrate = 10
sample = 40
samples = 10
[observe]
bins = 20
)";

// 4 replicas used to give "2 replicas × 10" twice; a relative target (as run.target reads it)
// is priced from the largest budget's value.
TEST(CostCommand, RunsDistinctLevelsAndPricesAPercentTarget) {
  ScratchDir d("cost-pct");
  const auto scene = scene_file(d, kScene);
  const auto r = run_cli("cost " + scene + " --quiet --threads 2 --set observe.bootstrap=20 " +
                         "--target R=0.5% --out " + d / "out");
  ASSERT_EQ(r.code, 0) << r.output;
  const json c = json::parse(read_text(d / "out/cost.json"));
  std::set<std::pair<int, double>> levels;
  for (const auto& l : c["levels"])
    levels.insert({l["replicas"].get<int>(), l["sample"].get<double>()});
  EXPECT_EQ(levels.size(), c["levels"].size());
  ASSERT_TRUE(c["scaling"].contains("R")) << c["scaling"].dump();
  const json& s = c["scaling"]["R"];
  ASSERT_TRUE(s.contains("target")) << s.dump();
  const double R = c["levels"].back()["observables"]["R"]["value"].get<double>();
  EXPECT_NEAR(s["target"].get<double>(), 0.005 * R, 1e-12 * R);
  EXPECT_NE(s["target_text"].get<std::string>().find("0.5 % of"), std::string::npos)
      << s["target_text"];
}

}  // namespace
}  // namespace roughgas::testing
