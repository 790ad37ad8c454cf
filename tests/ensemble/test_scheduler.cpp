// The one replica scheduler (ensemble/scheduler.hpp) and run_ensemble on top of it: the same
// bits for 1, 2 and 3 threads, an interrupt that stops it promptly, and a checkpoint that
// resumes to the uninterrupted bits.
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <filesystem>
#include <string>
#include <thread>
#include <vector>

#include "ensemble/ensemble.hpp"
#include "ensemble/scheduler.hpp"
#include "serial/bytes.hpp"
#include "tests/ensemble/driven_scene.hpp"
#include "tests/ensemble/replica_bits.hpp"

namespace roughgas {
namespace {

using Clock = std::chrono::steady_clock;

// Tiny: 64 rough disks driven by spin kicks, 5 replicas of a few thousand collisions. Built
// directly (not parsed), so the test depends on the ensemble module only.
Scene tiny_scene() {
  Scene s = test::driven_scene(64, 20.0, 60, 12, 11, "tiny");
  s.run.replicas = 5;
  s.run.equilibrate = 20;
  return s;
}

using testing::bits;

std::vector<std::vector<std::byte>> bits(const std::vector<ReplicaResult>& rs) {
  std::vector<std::vector<std::byte>> out;
  for (const auto& r : rs) out.push_back(bits(r));
  return out;
}

EnsembleOptions options(const Scene& scene, int threads) {
  EnsembleOptions o;
  o.first = 0;
  o.last = scene.run.replicas;
  o.threads = threads;
  o.fingerprint = "tiny";
  return o;
}

TEST(Scheduler, SameBitsForOneTwoAndThreeThreads) {
  const Scene scene = tiny_scene();
  const auto ref = run_ensemble(scene, options(scene, 1));
  ASSERT_FALSE(ref.interrupted);
  ASSERT_EQ(ref.results.size(), 5u);
  for (int i = 0; i < 5; ++i) {
    EXPECT_EQ(ref.results[i].index, i);
    EXPECT_TRUE(ref.results[i].ok()) << ref.results[i].status;
    EXPECT_GT(ref.results[i].collisions, 0u);
  }
  // Replicas differ from one another (each has its own stream).
  EXPECT_NE(bits(ref.results[0]), bits(ref.results[1]));
  for (const int threads : {2, 3}) {
    const auto run = run_ensemble(scene, options(scene, threads));
    ASSERT_FALSE(run.interrupted);
    EXPECT_EQ(bits(ref.results), bits(run.results)) << threads << " threads";
  }
}

TEST(Scheduler, ShardsAndJobTagsGiveTheSameReplicas) {
  const Scene scene = tiny_scene();
  const auto ref = run_ensemble(scene, options(scene, 2));
  // Replicas 3:5 alone are replicas 3 and 4 of the whole ensemble.
  auto o = options(scene, 2);
  o.first = 3;
  const auto shard = run_ensemble(scene, o);
  ASSERT_EQ(shard.results.size(), 2u);
  EXPECT_EQ(bits(shard.results[0]), bits(ref.results[3]));
  EXPECT_EQ(bits(shard.results[1]), bits(ref.results[4]));

  // The scheduler directly, two jobs interleaved on three threads: results come back tagged
  // and, stored by (job, index), match the single-ensemble runs.
  Scene other = tiny_scene();
  other.run.seed = 12;
  const auto ref_other = run_ensemble(other, options(other, 1));
  std::vector<std::vector<ReplicaResult>> got(2, std::vector<ReplicaResult>(5));
  ReplicaScheduler pool(3);
  EXPECT_EQ(pool.threads(), 3);
  for (int i = 0; i < 5; ++i) {
    pool.submit({&scene, i, 0});
    pool.submit({&other, i, 1});
  }
  int n = 0;
  const auto deadline = Clock::now() + std::chrono::seconds(120);
  while (n < 10 && Clock::now() < deadline)
    for (auto& f : pool.collect(std::chrono::milliseconds(50))) {
      got[f.job][f.result.index] = std::move(f.result);
      ++n;
    }
  ASSERT_EQ(n, 10);
  EXPECT_EQ(pool.pending(), 0);
  EXPECT_GT(pool.collisions(), 0u);
  EXPECT_EQ(bits(got[0]), bits(ref.results));
  EXPECT_EQ(bits(got[1]), bits(ref_other.results));
}

// Long replicas (many sampling instants), so none finishes before the interrupt lands.
Scene long_scene() {
  Scene s = tiny_scene();
  s.run.replicas = 3;
  s.run.sample = 200000;
  s.run.samples = 20000;
  return s;
}

TEST(Scheduler, InterruptStopsPromptly) {
  const Scene scene = long_scene();
  std::atomic<bool> interrupt{false};
  auto o = options(scene, 2);
  o.interrupt = &interrupt;
  std::jthread trigger([&] {
    std::this_thread::sleep_for(std::chrono::milliseconds(300));
    interrupt = true;
  });
  const auto t0 = Clock::now();
  const auto run = run_ensemble(scene, o);
  const double s = std::chrono::duration<double>(Clock::now() - t0).count();
  EXPECT_TRUE(run.interrupted);
  EXPECT_TRUE(run.results.empty());
  // 0.3 s until the flag, then at most one 0.1 s poll and one sampling interval per replica.
  EXPECT_LT(s, 3.0);
}

TEST(Scheduler, PauseAndCancelStopRunningReplicasPromptly) {
  const Scene scene = long_scene();
  ReplicaScheduler pool(2);
  for (int i = 0; i < 3; ++i) pool.submit({&scene, i});
  std::this_thread::sleep_for(std::chrono::milliseconds(200));
  EXPECT_EQ(pool.running(), 2);
  EXPECT_EQ(pool.queued().size(), 1u);
  auto t0 = Clock::now();
  pool.pause();
  pool.wait_stopped();
  EXPECT_LT(std::chrono::duration<double>(Clock::now() - t0).count(), 2.0);
  EXPECT_EQ(pool.running(), 0);
  EXPECT_EQ(pool.parked().size(), 2u);
  EXPECT_EQ(pool.pending(), 3);
  EXPECT_TRUE(pool.collect(std::chrono::milliseconds(0)).empty());
  // Parked replicas go first on resume; cancel drops every unfinished one.
  pool.resume();
  std::this_thread::sleep_for(std::chrono::milliseconds(100));
  t0 = Clock::now();
  pool.cancel();
  pool.wait_stopped();
  EXPECT_LT(std::chrono::duration<double>(Clock::now() - t0).count(), 2.0);
  EXPECT_EQ(pool.pending(), 0);
  EXPECT_TRUE(pool.unfinished().empty());
}

TEST(Scheduler, CheckpointResumesToTheUninterruptedBits) {
  Scene scene = tiny_scene();
  scene.run.sample = 3000;
  scene.run.samples = 200;
  const auto ref = run_ensemble(scene, options(scene, 2));
  ASSERT_FALSE(ref.interrupted);

  const auto dir =
      std::filesystem::temp_directory_path() /
      ("roughgas-scheduler-" + std::to_string(::testing::UnitTest::GetInstance()->random_seed()));
  std::filesystem::create_directories(dir);
  const std::string ckpt = (dir / "checkpoint.bin").string();
  std::atomic<bool> interrupt{false};
  auto o = options(scene, 2);
  o.interrupt = &interrupt;
  o.checkpoint_path = ckpt;
  o.checkpoint_every_s = 0.05;  // periodic pauses on the way too
  // Mid-way through a run as long as the reference (its checkpoint pauses only lengthen it).
  const auto mid_way = std::chrono::duration<double>(0.4 * ref.wall_s);
  std::jthread trigger([&] {
    std::this_thread::sleep_for(mid_way);
    interrupt = true;
  });
  const auto cut = run_ensemble(scene, o);
  trigger.join();
  if (!cut.interrupted) GTEST_SKIP() << "finished before the interrupt";
  ASSERT_TRUE(std::filesystem::exists(ckpt));
  interrupt = false;
  for (const int threads : {1, 3}) {
    o.threads = threads;
    o.checkpoint_every_s = 0;
    const auto resumed = run_ensemble(scene, o, ckpt);
    ASSERT_FALSE(resumed.interrupted);
    EXPECT_EQ(bits(ref.results), bits(resumed.results)) << threads << " threads";
  }
  // A checkpoint of another scene is refused.
  o.fingerprint = "other";
  EXPECT_THROW(run_ensemble(scene, o, ckpt), std::runtime_error);
  std::filesystem::remove_all(dir);
}

TEST(Scheduler, ThrowingReplicaIsRecordedNotFatal) {
  // Replicas of a model the engine refuses (N = 0) throw on start; they come back as failed
  // results, and the good replicas next to them are unaffected.
  const Scene scene = tiny_scene();
  Scene broken = scene;
  broken.model.N = 0;
  ReplicaScheduler pool(2);
  for (int i = 0; i < 3; ++i) {
    pool.submit({&broken, i, 1});
    pool.submit({&scene, i, 0});
  }
  const auto ref = run_ensemble(scene, options(scene, 1));
  int n = 0;
  const auto deadline = Clock::now() + std::chrono::seconds(60);
  while (n < 6 && Clock::now() < deadline)
    for (auto& f : pool.collect(std::chrono::milliseconds(20))) {
      ++n;
      if (f.job == 1) {
        EXPECT_EQ(f.result.status.rfind("failed: engine: N must be", 0), 0u) << f.result.status;
      } else {
        EXPECT_EQ(bits(f.result), bits(ref.results[f.result.index]));
      }
    }
  EXPECT_EQ(n, 6);
}

}  // namespace
}  // namespace roughgas
