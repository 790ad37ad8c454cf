// The ensemble through the real command: determinism across thread counts, sharding + merge,
// checkpoint + resume, and the steady-state verdict for scenes that have none.
#include <gtest/gtest.h>
#include <signal.h>

#include "tests/e2e/cli_harness.hpp"

namespace roughgas::testing {
namespace {

// Small but real: 256 rough disks driven by spin kicks, 6 replicas.
const std::string kScene = small_scene_text(50);

TEST(EnsembleCli, SameBitsForOneAndTwoThreads) {
  ScratchDir d("threads");
  const auto scene = scene_file(d, kScene);
  const auto a = run_cli("run " + scene + " --quiet --threads 1 --out " + d / "t1");
  const auto b = run_cli("run " + scene + " --quiet --threads 2 --out " + d / "t2");
  ASSERT_EQ(a.code, 0) << a.output;
  ASSERT_EQ(b.code, 0) << b.output;
  EXPECT_EQ(summary_without_timing(d / "t1"), summary_without_timing(d / "t2"));
  EXPECT_EQ(read_text(d / "t1/histograms.csv"), read_text(d / "t2/histograms.csv"));
  EXPECT_EQ(read_text(d / "t1/timeseries.csv"), read_text(d / "t2/timeseries.csv"));
}

TEST(EnsembleCli, ShardsMergeToTheUnshardedResult) {
  ScratchDir d("shards");
  const auto scene = scene_file(d, kScene);
  ASSERT_EQ(run_cli("run " + scene + " --quiet --threads 2 --out " + d / "all").code, 0);
  ASSERT_EQ(run_cli("run " + scene + " --quiet --replicas 0:2 --out " + d / "s0").code, 0);
  ASSERT_EQ(run_cli("run " + scene + " --quiet --replicas 2:6 --out " + d / "s1").code, 0);
  // Shards in any order on the command line.
  const auto m = run_cli("merge " + d / "merged" + " " + d / "s1" + " " + d / "s0");
  ASSERT_EQ(m.code, 0) << m.output;
  EXPECT_EQ(summary_without_timing(d / "all"), summary_without_timing(d / "merged"));
  EXPECT_EQ(read_text(d / "all/histograms.csv"), read_text(d / "merged/histograms.csv"));
}

TEST(EnsembleCli, MergeRefusesGapsAndForeignShards) {
  ScratchDir d("badmerge");
  const auto scene = scene_file(d, kScene);
  ASSERT_EQ(run_cli("run " + scene + " --quiet --replicas 0:2 --out " + d / "s0").code, 0);
  ASSERT_EQ(run_cli("run " + scene + " --quiet --replicas 3:6 --out " + d / "s2").code, 0);
  ASSERT_EQ(run_cli("run " + scene + " --quiet --seed 8 --replicas 2:3 --out " + d / "other").code,
            0);
  const auto gap = run_cli("merge " + d / "m1" + " " + d / "s0" + " " + d / "s2");
  EXPECT_EQ(gap.code, 2) << gap.output;
  EXPECT_NE(gap.output.find("gap"), std::string::npos) << gap.output;
  const auto foreign =
      run_cli("merge " + d / "m2" + " " + d / "s0" + " " + d / "other" + " " + d / "s2");
  EXPECT_EQ(foreign.code, 2) << foreign.output;
  EXPECT_FALSE(std::filesystem::exists(d / "m1/summary.json"));
  EXPECT_FALSE(std::filesystem::exists(d / "m2/summary.json"));
}

TEST(EnsembleCli, InterruptedRunResumesToTheSameBits) {
  ScratchDir d("resume");
  // Longer spans so the interrupt lands mid-run.
  std::string text = kScene;
  text.replace(text.find("sample = 200"), 12, "sample = 3000");
  const auto scene = scene_file(d, text);
  ASSERT_EQ(run_cli("run " + scene + " --quiet --threads 2 --out " + d / "full").code, 0);

  const std::string out = d / "cut";
  const pid_t pid = fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    execl(ROUGHGAS_EXE, ROUGHGAS_EXE, "run", scene.c_str(), "--quiet", "--threads", "2", "--out",
          out.c_str(), static_cast<char*>(nullptr));
    _exit(127);
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(400));
  kill(pid, SIGINT);
  int st = 0;
  waitpid(pid, &st, 0);
  ASSERT_TRUE(WIFEXITED(st));
  ASSERT_EQ(WEXITSTATUS(st), 4) << "the run should have been interrupted with a checkpoint";
  ASSERT_TRUE(std::filesystem::exists(out + "/checkpoint.bin"));
  EXPECT_FALSE(std::filesystem::exists(out + "/summary.json"));

  const auto resumed = run_cli("run " + scene + " --quiet --threads 1 --resume " + out);
  ASSERT_EQ(resumed.code, 0) << resumed.output;
  EXPECT_EQ(summary_without_timing(d / "full"), summary_without_timing(out));
  EXPECT_FALSE(std::filesystem::exists(out + "/checkpoint.bin"));
}

TEST(EnsembleCli, PeriodicCheckpointsDoNotChangeTheResult) {
  ScratchDir d("periodic");
  const auto scene = scene_file(d, kScene);
  ASSERT_EQ(run_cli("run " + scene + " --quiet --out " + d / "a").code, 0);
  ASSERT_EQ(run_cli("run " + scene + " --quiet --checkpoint-every 0.05 --out " + d / "b").code, 0);
  EXPECT_EQ(summary_without_timing(d / "a"), summary_without_timing(d / "b"));
}

TEST(EnsembleCli, CorruptOrForeignCheckpointIsRefused) {
  ScratchDir d("corrupt");
  const auto scene = scene_file(d, kScene);
  std::filesystem::create_directories(d / "c");
  write_text(d / "c/checkpoint.bin", "definitely not a checkpoint");
  const auto r = run_cli("run " + scene + " --quiet --resume " + d / "c");
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_NE(r.output.find("checkpoint"), std::string::npos) << r.output;
  EXPECT_FALSE(std::filesystem::exists(d / "c/summary.json"));
}

TEST(EnsembleCli, NoSteadyStateIsReportedAsNotReached) {
  ScratchDir d("nosteady");
  // r_t = -1: rotation decouples, T_rot grows without bound under spin kicks.
  std::string smooth = kScene;
  smooth.replace(smooth.find("r_t = 1.0"), 9, "r_t = -1.0");
  auto r = run_cli("run " + scene_file(d, smooth) + " --quiet --out " + d / "smooth");
  ASSERT_EQ(r.code, 0) << r.output;
  auto s = nlohmann::json::parse(read_text(d / "smooth/summary.json"));
  EXPECT_FALSE(s["steady_state"]["reached"].get<bool>());
  EXPECT_NE(s["steady_state"]["detail"].get<std::string>().find("r_t = -1"), std::string::npos);
  EXPECT_FALSE(s["theory"]["exists"].get<bool>());
  // T_rot grows at H_dr = f_dr T_dr = 20 per unit time.
  const auto& g = s["observables"]["dT_rot_dt"];
  EXPECT_NEAR(g["value"].get<double>(), 20.0, 4 * g["error"].get<double>() + 0.02 * 20.0);

  // r = 1 and r_t = 1: nothing dissipates.
  std::string elastic = kScene;
  elastic.replace(elastic.find("r = 0.5"), 7, "r = 1.0");
  r = run_cli("run " + scene_file(d, elastic) + " --quiet --out " + d / "elastic");
  ASSERT_EQ(r.code, 0) << r.output;
  s = nlohmann::json::parse(read_text(d / "elastic/summary.json"));
  EXPECT_FALSE(s["steady_state"]["reached"].get<bool>());
  EXPECT_FALSE(s["theory"]["exists"].get<bool>());
}

TEST(EnsembleCli, SummaryHasTheContractKeys) {
  ScratchDir d("contract");
  const auto r = run_cli("run " + scene_file(d, kScene) + " --quiet --out " + d / "o");
  ASSERT_EQ(r.code, 0) << r.output;
  const auto s = nlohmann::json::parse(read_text(d / "o/summary.json"));
  for (const char* k :
       {"version", "scene", "replicas", "seed", "cost", "steady_state", "observables", "theory"})
    EXPECT_TRUE(s.contains(k)) << k;
  for (const char* k : {"wall_s", "cpu_s", "collisions", "collisions_per_s"})
    EXPECT_TRUE(s["cost"].contains(k)) << k;
  for (const char* k : {"T_tr", "T_rot", "R", "collision_rate", "alpha_omega", "alpha_v"}) {
    ASSERT_TRUE(s["observables"].contains(k)) << k;
    EXPECT_TRUE(s["observables"][k].contains("value")) << k;
    EXPECT_TRUE(s["observables"][k].contains("error")) << k;
    EXPECT_TRUE(s["observables"][k].contains("text")) << k;
  }
  EXPECT_EQ(s["replicas"].get<int>(), 6);
  // Every CSV starts with a # header naming the version, scene and seed.
  for (const char* f : {"replicas.csv", "histograms.csv", "timeseries.csv"}) {
    const auto t = read_text(d / "o/" + std::string(f));
    EXPECT_EQ(t.rfind("# roughgas ", 0), 0u) << f;
    EXPECT_NE(t.find("seed 7"), std::string::npos) << f;
  }
  // The energy balance holds in a steady state: dissipation = injection = H_dr / 2 per particle.
  const auto& obs = s["observables"];
  EXPECT_NEAR(obs["injection_rate"]["value"].get<double>(), 10.0, 0.5);
  EXPECT_NEAR(obs["dissipation_rate"]["value"].get<double>(), 10.0, 1.0);
}

}  // namespace
}  // namespace roughgas::testing
