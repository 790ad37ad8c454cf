// What a run says while it works: the estimate before it starts and the console verdict.
#include "app/progress.hpp"

#include <gtest/gtest.h>

#include <string>

#include "analysis/summary.hpp"

namespace roughgas::app {
namespace {

bool has(const std::string& s, const std::string& part) {
  return s.find(part) != std::string::npos;
}

TEST(Progress, EveryPhaseHasItsLabel) {
  EXPECT_EQ(phase_label(Phase::prepare), "prepare");
  EXPECT_EQ(phase_label(Phase::equilibrate), "equilibrate");
  EXPECT_EQ(phase_label(Phase::sample), "sample");
  EXPECT_EQ(phase_label(Phase::analyse), "analyse");
  EXPECT_EQ(phase_label(Phase::bootstrap), "bootstrap");
  EXPECT_EQ(phase_label(Phase::figures), "figures");
}

TEST(Progress, TheEstimateGrowsWithTheWorkAndNamesTimeAndMemory) {
  Scene s;
  s.model.N = 1024;
  s.run.equilibrate = 200;
  s.run.sample = 1000;
  const std::string line = estimate_line(s, 16, 2);
  EXPECT_TRUE(has(line, "16 replicas x 0.614 M collisions on 2 threads")) << line;
  EXPECT_TRUE(has(line, "simulation about")) << line;
  EXPECT_TRUE(has(line, "peak memory about")) << line;
  // 16 replicas on 2 threads: 8 waves of 614 400 collisions at the assumed rate.
  const double seconds = 8 * 614400 / assumed_rate_per_thread(1024);
  EXPECT_TRUE(has(line, "about " + std::to_string(static_cast<int>(seconds + 0.5)) + " s")) << line;
  // Larger systems are slower per collision (memory latency), never faster.
  double last = assumed_rate_per_thread(100);
  for (int N : {1000, 10000, 100000, 1000000, 20000000}) {
    EXPECT_LE(assumed_rate_per_thread(N), last) << N;
    last = assumed_rate_per_thread(N);
  }
  EXPECT_GT(assumed_rate_per_thread(20000000), 1e5);
}

TEST(Progress, TheConsoleVerdictIsOneShortLinePerObservable) {
  analysis::SteadyStateVerdict v;
  v.verdict = stats::Verdict::reached;
  v.detail =
      "T_tr drift between halves 1.13(35)% of mean: within 3σ (Student-t threshold 9.2 at 3 "
      "dof); linear trend over span 1.9(8)% of mean: within 3σ (Student-t threshold 9.2 at 3 "
      "dof) (spread of 4 replicas); T_rot drift between halves 0.20(20)% of mean: within 3σ "
      "(Student-t threshold 9.2 at 3 dof); linear trend over span 0.2(5)% of mean: within 3σ "
      "(Student-t threshold 9.2 at 3 dof) (spread of 4 replicas)";
  const auto lines = steady_state_lines(v);
  ASSERT_EQ(lines.size(), 3u);
  EXPECT_EQ(lines[0], "steady state: reached");
  EXPECT_EQ(lines[1],
            "  T_tr: drift between halves 1.13(35)% of mean: within 3σ; linear trend over span "
            "1.9(8)% of mean: within 3σ");
  EXPECT_TRUE(has(lines[2], "T_rot: drift between halves 0.20(20)%")) << lines[2];
}

TEST(Progress, FewReplicasGiveOneWordPerReplicaNotAParagraph) {
  analysis::SteadyStateVerdict v;
  v.verdict = stats::Verdict::not_reached;
  const std::string blocking =
      " (errors from blocking the second half, 50 samples; that blocking is unreliable "
      "(plateau not reached with >= 8 blocks))";
  v.detail =
      "replica 0: T_tr drift between halves 1.0(1.4)% of mean: within 3σ (Student-t "
      "threshold 3.8 at 11 dof); linear trend over span -0.3(2.4)% of mean: within 3σ" +
      blocking +
      ": too short to decide (12 blocks, second half 16 correlation times); replica 1: "
      "T_tr drift between halves 2.8(8)% of mean: within 3σ; linear trend over span "
      "5.8(1.5)% of mean: beyond 3σ" +
      blocking +
      " (fewer than 4 replicas: each tested on its own blocked series); mean-field "
      "theory: no steady state";
  const auto lines = steady_state_lines(v);
  ASSERT_EQ(lines.size(), 3u) << lines.back();
  EXPECT_EQ(lines[1],
            "  T_tr, each replica alone: replica 0 too short to decide, replica 1 beyond 3σ");
  EXPECT_EQ(lines[2], "  mean-field theory: no steady state");
  for (const auto& l : lines) EXPECT_LT(l.size(), 200u) << l;
}

}  // namespace
}  // namespace roughgas::app
