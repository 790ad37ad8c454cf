// The kick cycle (analysis Summary::kick_cycle, summary.json "kick_cycle", reports/kick_cycle):
// from real replicas at f_dr ~ 0.1 Omega it shows the sawtooth a kick draws in T_rot, holds
// every snapshot once, survives summary.json, and the report shows it only below a few Omega.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "analysis/summarize.hpp"
#include "ensemble/replica.hpp"
#include "reports/kick_cycle.hpp"
#include "reports/summary_json.hpp"
#include "tests/ensemble/driven_scene.hpp"

namespace fs = std::filesystem;
using namespace roughgas;

namespace {

Scene slow_kicks() {
  Scene s = test::driven_scene(96, 0.13, 40, 80, 21, "kick-cycle");
  s.model.tc = 1e-5;
  s.model.rotational = engine::Driving{0.13, 10.0};  // Omega ~ 1.3 at these temperatures
  s.model.T_tr0 = 0.5;
  s.model.T_rot0 = 1.0;
  s.run.replicas = 4;
  s.run.equilibrate = 20;
  s.observe.hist_omega = s.observe.hist_v = false;  // no fits needed here
  s.observe.snapshot = false;
  return s;
}

analysis::Summary summary_of(const Scene& s) {
  std::vector<ReplicaResult> rs;
  for (int k = 0; k < s.run.replicas; ++k) {
    ReplicaRun run(s, k);
    EXPECT_TRUE(run.run(nullptr, nullptr));
    rs.push_back(run.result());
  }
  return analysis::summarize(s, rs, analysis::AnalysisOptions{});
}

TEST(KickCycle, SawtoothFromReplicasAndEverySnapshotOnce) {
  const Scene s = slow_kicks();
  const auto sum = summary_of(s);
  ASSERT_TRUE(sum.kick_cycle);
  const auto& kc = *sum.kick_cycle;
  ASSERT_EQ(kc.bins.size(), static_cast<std::size_t>(kKickBins));
  std::uint64_t n = 0;
  for (const auto& b : kc.bins) n += b.snapshots;
  EXPECT_EQ(n, static_cast<std::uint64_t>(s.run.replicas * s.run.samples));
  EXPECT_DOUBLE_EQ(kc.f_dr, 0.13);
  EXPECT_GT(kc.collision_rate, 5 * kc.f_dr);
  // Right after a kick T_rot is at its highest, right before the next one at its lowest; the
  // time average lies between.
  const auto& first = kc.bins.front().T_rot;
  const auto& last = kc.bins.back().T_rot;
  ASSERT_TRUE(first.error && last.error);
  EXPECT_GT(first.value - last.value, 5 * (*first.error + *last.error));
  const double avg = sum.find("T_rot")->value;
  EXPECT_LT(last.value, avg);
  EXPECT_GT(first.value, avg);
  EXPECT_TRUE(reports::kick_cycle_shown(sum));

  // summary.json: a new key that reads back to the same values and texts.
  const auto j = reports::to_json(sum);
  ASSERT_TRUE(j.contains("kick_cycle"));
  const auto back = reports::summary_from_json(j);
  ASSERT_TRUE(back.kick_cycle);
  ASSERT_EQ(back.kick_cycle->bins.size(), kc.bins.size());
  for (std::size_t b = 0; b < kc.bins.size(); ++b) {
    EXPECT_EQ(back.kick_cycle->bins[b].T_rot.text, kc.bins[b].T_rot.text);
    EXPECT_EQ(back.kick_cycle->bins[b].K_omega.value, kc.bins[b].K_omega.value);
    EXPECT_EQ(back.kick_cycle->bins[b].snapshots, kc.bins[b].snapshots);
  }
  EXPECT_EQ(reports::to_json(back), j);

  // The report section: a table row and a CSV line per bin.
  const fs::path dir = fs::temp_directory_path() / "roughgas-kick-cycle-test";
  fs::remove_all(dir);
  fs::create_directories(dir);
  const std::string md = reports::kick_cycle_section(dir.string(), sum);
  EXPECT_NE(md.find("## Kick cycle"), std::string::npos);
  EXPECT_EQ(reports::kick_cycle_table(kc).rows.size(), kc.bins.size());
  std::ifstream csv(dir / "kick_cycle.csv");
  int lines = 0;
  for (std::string line; std::getline(csv, line);) ++lines;
  EXPECT_EQ(lines, 2 + kKickBins);
  fs::remove_all(dir);

  // Kicks faster than a few collision rates: the cycle is not shown.
  auto fast = sum;
  fast.kick_cycle->f_dr = 10 * kc.collision_rate;
  EXPECT_FALSE(reports::kick_cycle_shown(fast));
  EXPECT_EQ(reports::kick_cycle_section(dir.string(), fast), "");
}

// A fixed snapshot phase keeps no kick cycle, nor does an undriven scene.
TEST(KickCycle, AbsentWithoutTimePhaseOrDriving) {
  Scene s = slow_kicks();
  s.run.replicas = 2;
  s.run.samples = 12;
  s.observe.phase = SnapshotPhase::after_kick;
  EXPECT_FALSE(summary_of(s).kick_cycle);
  s.observe.phase = SnapshotPhase::time;
  s.model.rotational.reset();
  EXPECT_FALSE(summary_of(s).kick_cycle);
}

}  // namespace
