// The runner end to end: growth toward run.target, the cost split, shards.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>

#include "tests/e2e/cli_harness.hpp"

namespace roughgas::testing {
namespace {

using nlohmann::json;

// 64 disks: every run here takes well under a second of simulation.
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
replicas = 2
seed = 3
equilibrate = 20
sample = 60
samples = 20
[observe]
bins = 40
bootstrap = 200
)";

json summary_of(const std::string& dir) {
  return json::parse(read_text(dir + "/summary.json"));
}

TEST(Pipeline, GrowingTowardATargetKeepsEveryReplicasBits) {
  ScratchDir d("grow");
  const auto scene = scene_file(d, kScene);
  const auto g = run_cli("run " + scene + " --quiet --threads 2 --target T_tr=1.5% --set " +
                         "run.max_replicas=24 --out " + d / "grown");
  ASSERT_EQ(g.code, 0) << g.output;
  const json s = summary_of(d / "grown");
  ASSERT_TRUE(s.contains("target")) << s.dump(1);
  const json& t = s["target"];
  const int n = s["replicas"].get<int>();
  // Batches grow from run.replicas to the final count.
  ASSERT_GE(t["batches"].size(), 1u);
  EXPECT_EQ(t["batches"][0].get<int>(), 2);
  EXPECT_EQ(t["batches"].back().get<int>(), n);
  const double err = s["observables"]["T_tr"]["error"].get<double>();
  const double value = s["observables"]["T_tr"]["value"].get<double>();
  if (t["stopped_by"] == "every target met") {
    EXPECT_LE(err, 0.015 * value);
    EXPECT_TRUE(t["targets"][0]["met"].get<bool>());
  } else {
    EXPECT_EQ(n, 24) << t.dump();
    EXPECT_GT(err, 0.015 * value);
  }
  EXPECT_GT(t["predicted_replicas"].get<int>(), 0);
  // The same n replicas run in one go give the same numbers: replica k keeps its stream.
  const auto once = run_cli("run " + scene + " --quiet --threads 1 --replicas " +
                            std::to_string(n) + " --out " + d / "once");
  ASSERT_EQ(once.code, 0) << once.output;
  const json o = summary_of(d / "once");
  for (const char* key : {"T_tr", "T_rot", "R", "collision_rate", "alpha_omega"})
    EXPECT_EQ(s["observables"][key].dump(), o["observables"][key].dump()) << key;
}

TEST(Pipeline, AnUnreachableTargetStopsAtTheCap) {
  ScratchDir d("cap");
  const auto scene = scene_file(d, kScene);
  const auto r = run_cli("run " + scene + " --quiet --target T_tr=1e-9 --target R=1% " +
                         "--set run.max_replicas=5 --out " + d / "out");
  ASSERT_EQ(r.code, 0) << r.output;
  const json s = summary_of(d / "out");
  EXPECT_EQ(s["replicas"].get<int>(), 5);
  EXPECT_EQ(s["target"]["stopped_by"].get<std::string>(), "run.max_replicas = 5 reached");
  EXPECT_FALSE(s["target"]["targets"][0]["met"].get<bool>());
  EXPECT_EQ(s["target"]["targets"][1]["wanted_text"].get<std::string>(), "1%");
}

TEST(Pipeline, CostSplitsThePhasesAndTheManifestQuotesTheTotal) {
  ScratchDir d("cost");
  const auto scene = scene_file(d, kScene);
  ASSERT_EQ(run_cli("run " + scene + " --quiet --out " + d / "out").code, 0);
  const json c = summary_of(d / "out")["cost"];
  for (const char* k : {"simulate_s", "analyse_s", "report_s"})
    EXPECT_GT(c[k].get<double>(), 0) << k;
  const double parts =
      c["simulate_s"].get<double>() + c["analyse_s"].get<double>() + c["report_s"].get<double>();
  EXPECT_GE(c["wall_s"].get<double>(), parts * 0.999);
  EXPECT_LE(c["wall_s"].get<double>(), parts + 1.0);  // saving replicas.bin, scene.toml
  // Building the initial states is part of the simulation: each replica's share of it, summed
  // over replicas that ran on at most two threads at once.
  EXPECT_GT(c["prepare_s"].get<double>(), 0);
  EXPECT_LE(c["prepare_s"].get<double>(), 2 * c["simulate_s"].get<double>());
  const json m = json::parse(read_text(d / "out/manifest.json"));
  EXPECT_EQ(m["wall_s"].get<double>(), c["wall_s"].get<double>());
  EXPECT_EQ(m["report_s"].get<double>(), c["report_s"].get<double>());
}

TEST(Pipeline, AShardWritesItsReplicasAndAShortSummaryAndMergeTheReport) {
  ScratchDir d("shard");
  std::string text = kScene;
  text.replace(text.find("replicas = 2"), 12, "replicas = 4");
  const auto scene = scene_file(d, text);
  ASSERT_EQ(run_cli("run " + scene + " --quiet --replicas 0:2 --out " + d / "a").code, 0);
  ASSERT_EQ(run_cli("run " + scene + " --quiet --replicas 2:4 --out " + d / "b").code, 0);
  for (const char* f : {"summary.json", "replicas.bin", "scene.toml"})
    EXPECT_TRUE(std::filesystem::exists(d / "a/" + f)) << f;
  for (const char* f : {"report.md", "report.html", "histograms.csv", "manifest.json"})
    EXPECT_FALSE(std::filesystem::exists(d / "a/" + f)) << f;
  const json a = summary_of(d / "a");
  EXPECT_FALSE(a["observables"]["alpha_omega"].contains("resamples"));
  EXPECT_NE(a["observables"]["alpha_omega"]["method"].get<std::string>().find("a shard"),
            std::string::npos);
  const auto m = run_cli("merge " + d / "m" + " " + d / "a" + " " + d / "b" + " --quiet");
  ASSERT_EQ(m.code, 0) << m.output;
  EXPECT_TRUE(std::filesystem::exists(d / "m/report.md"));
  const json s = summary_of(d / "m");
  EXPECT_TRUE(s["observables"]["alpha_omega"].contains("resamples"));
  // The merge equals the whole ensemble run at once.
  ASSERT_EQ(run_cli("run " + scene + " --quiet --out " + d / "all").code, 0);
  EXPECT_EQ(s["observables"].dump(), summary_of(d / "all")["observables"].dump());
}

// Replica k's stream depends only on (seed, k): a finished run grown to more replicas is the
// ensemble run at once, bit for bit, and only the new replicas are simulated.
TEST(Pipeline, GrowingAFinishedRunEqualsRunningAllReplicasAtOnce) {
  ScratchDir d("grow-finished");
  const auto scene = scene_file(d, kScene);
  ASSERT_EQ(run_cli("run " + scene + " --quiet --out " + d / "g").code, 0);
  const auto g = run_cli("run --resume " + d / "g" + " --replicas 4");
  ASSERT_EQ(g.code, 0) << g.output;
  EXPECT_NE(g.output.find("replicas 2..3"), std::string::npos) << g.output;
  ASSERT_EQ(run_cli("run " + scene + " --quiet --replicas 4 --out " + d / "all").code, 0);
  const json a = summary_of(d / "g"), b = summary_of(d / "all");
  EXPECT_EQ(a["replicas"], 4);
  EXPECT_EQ(a["observables"].dump(), b["observables"].dump());
  EXPECT_EQ(a["fits"].dump(), b["fits"].dump());
  EXPECT_EQ(a["scene"].dump(), b["scene"].dump());
  EXPECT_EQ(read_text(d / "g/histograms.csv"), read_text(d / "all/histograms.csv"));
  // Not fewer replicas, and not another scene: the message names the key.
  const auto fewer = run_cli("run --resume " + d / "g" + " --replicas 3");
  EXPECT_EQ(fewer.code, 2);
  EXPECT_NE(fewer.output.find("N > 4"), std::string::npos) << fewer.output;
  const auto other =
      run_cli("run " + scene + " --set collision.r=0.6 --resume " + d / "g" + " --replicas 6");
  EXPECT_EQ(other.code, 2);
  EXPECT_NE(other.output.find("collision.r = 0.6"), std::string::npos) << other.output;
}

TEST(Pipeline, MergeNamesTheKeyTheShardsDifferIn) {
  ScratchDir d("merge-differs");
  const auto scene = scene_file(d, kScene);
  ASSERT_EQ(run_cli("run " + scene + " --quiet --out " + d / "a").code, 0);
  ASSERT_EQ(
      run_cli("run " + scene + " --quiet --set run.replicas=6 --replicas 2:6 --out " + d / "b")
          .code,
      0);
  const auto m = run_cli("merge " + d / "m" + " " + d / "a" + " " + d / "b" + " --quiet");
  EXPECT_EQ(m.code, 2);
  EXPECT_NE(m.output.find("run.replicas = 6"), std::string::npos) << m.output;
  EXPECT_NE(m.output.find("--resume"), std::string::npos) << m.output;
}

// report --fit-range/--fit-method re-fit from replicas.bin: the window [-3, 3]
// gives the alpha the run's own fit-range scan found at |x| <= 3, and least squares the alpha of
// the paper's fit, each now with the bootstrap error; the simulation is not rerun.
TEST(Pipeline, ReportRefitsFromTheSavedHistograms) {
  ScratchDir d("refit");
  const auto scene = scene_file(d, kScene);
  ASSERT_EQ(run_cli("run " + scene + " --quiet --out " + d / "out").code, 0);
  const json before = summary_of(d / "out");
  double at3 = NAN;
  for (const auto& p : before["fits"]["omega"]["alpha_vs_range"])
    if (p["x_max"].get<double>() == 3.0) at3 = p["alpha"].get<double>();
  ASSERT_TRUE(std::isfinite(at3)) << before["fits"]["omega"].dump();

  const auto r = run_cli("report " + d / "out" + " --fit-range -3:3");
  ASSERT_EQ(r.code, 0) << r.output;
  // Beside the default, never over it: the run's own summary.json is untouched.
  EXPECT_EQ(summary_of(d / "out").dump(), before.dump());
  const json w = summary_of(d / "out/refit_-3_3");
  EXPECT_EQ(w["scene"]["source"], before["scene"]["source"]);
  EXPECT_NEAR(w["observables"]["alpha_omega"]["value"].get<double>(), at3, 1e-6);
  EXPECT_TRUE(w["observables"]["alpha_omega"].contains("error"));
  EXPECT_NE(w["observables"]["alpha_omega"]["method"].get<std::string>().find("fit window"),
            std::string::npos);
  EXPECT_EQ(w["analysis"]["fit_window"].dump(), "[-3.0,3.0]");
  // Nothing was simulated again.
  EXPECT_EQ(w["cost"]["simulate_s"], before["cost"]["simulate_s"]);
  EXPECT_EQ(w["observables"]["T_tr"].dump(), before["observables"]["T_tr"].dump());
  EXPECT_NE(read_text(d / "out/refit_-3_3/report.md").find("fit window"), std::string::npos);

  ASSERT_EQ(run_cli("report " + d / "out" + " --fit-range all --fit-method least-squares").code, 0);
  const json ls = summary_of(d / "out/refit_all_least-squares");
  EXPECT_NEAR(ls["observables"]["alpha_omega"]["value"].get<double>(),
              before["observables"]["alpha_omega_paper_fit"]["value"].get<double>(), 1e-9);
  EXPECT_EQ(ls["analysis"]["fit_method"], "least-squares");
  EXPECT_FALSE(ls["analysis"].contains("fit_window"));

  ASSERT_EQ(run_cli("report " + d / "out" + " --fit-range all --fit-method likelihood").code, 0);
  EXPECT_EQ(summary_of(d / "out/refit_all")["observables"]["alpha_omega"]["value"],
            before["observables"]["alpha_omega"]["value"]);

  // Bad windows and folders without replicas are refused with one line, exit 2.
  for (const char* bad : {" --fit-range 3:-3", " --fit-range -99:3", " --fit-method median"}) {
    const auto b = run_cli("report " + d / "out" + bad);
    EXPECT_EQ(b.code, 2) << bad << ": " << b.output;
  }
  ASSERT_EQ(run_cli("sweep " + scene + " --quiet --vary collision.r=0.5 --out " + d / "sw").code,
            0);
  const auto b = run_cli("report " + d / "sw" + " --fit-range -3:3");
  EXPECT_EQ(b.code, 2) << b.output;
  EXPECT_NE(b.output.find("re-fit a point's folder"), std::string::npos) << b.output;
  EXPECT_TRUE(std::filesystem::exists(d / "sw/r=0.5/summary.json"));
}

// theory --vary: one row per point, each the theory `roughgas theory --set` prints there.
TEST(Pipeline, TheoryVaryWritesOneRowPerPointAsTheoryPrintsIt) {
  ScratchDir d("theory");
  const auto scene = scene_file(d, kScene);
  const auto r =
      run_cli("theory " + scene + " --vary collision.r=0.1,0.9 --vary collision.r_t=-0.5,1 --out " +
              d / "t");
  ASSERT_EQ(r.code, 0) << r.output;
  const json t = json::parse(read_text(d / "t/theory.json"));
  ASSERT_EQ(t["points"].size(), 4u);
  const std::string csv = read_text(d / "t/theory.csv");
  EXPECT_EQ(csv.rfind("# roughgas ", 0), 0u) << csv;
  EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), 2 + 4) << csv;
  for (const auto& p : t["points"]) {
    const std::string r_ = p["point"]["collision.r"], rt = p["point"]["collision.r_t"];
    const auto one =
        run_cli("theory " + scene + " --set collision.r=" + r_ + " --set collision.r_t=" + rt);
    ASSERT_EQ(one.code, 0);
    EXPECT_EQ(json::parse(one.output).dump(), p["theory"].dump()) << r_ << " " << rt;
  }
  // A bad value anywhere: nothing written.
  const auto bad = run_cli("theory " + scene + " --vary collision.r=0.5,1.5 --out " + d / "u");
  EXPECT_EQ(bad.code, 2) << bad.output;
  EXPECT_NE(bad.output.find("collision.r"), std::string::npos) << bad.output;
  EXPECT_FALSE(std::filesystem::exists(d / "u/theory.json"));
}

// A second theory table into the same folder replaces the first (a 0.1 s calculation the user
// asked for); the user's other files stay, and a run in the folder still needs --replace.
TEST(Pipeline, TheoryVaryAgainReplacesItsTableAndKeepsOtherFiles) {
  ScratchDir d("theory-again");
  const auto scene = scene_file(d, kScene);
  ASSERT_EQ(
      run_cli("theory " + scene + " --quiet --vary collision.r=0.1,0.5 --out " + d / "t").code, 0);
  write_text(d / "t/notes.txt", "mine\n");
  const auto again =
      run_cli("theory " + scene + " --quiet --vary collision.r=0.2 --out " + d / "t");
  ASSERT_EQ(again.code, 0) << again.output;
  EXPECT_EQ(json::parse(read_text(d / "t/theory.json"))["points"].size(), 1u);
  EXPECT_EQ(read_text(d / "t/notes.txt"), "mine\n");
  write_text(d / "t/summary.json", "{}\n");
  const auto run_there =
      run_cli("theory " + scene + " --quiet --vary collision.r=0.3 --out " + d / "t");
  EXPECT_EQ(run_there.code, 2) << run_there.output;
  EXPECT_NE(run_there.output.find("--replace"), std::string::npos) << run_there.output;
}

}  // namespace
}  // namespace roughgas::testing
