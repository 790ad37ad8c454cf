// In the ensemble: a replica sees its stop flag within milliseconds
// even when kicks come by the billion between collisions or sampling instants, stopping and
// resuming anywhere keeps the bits, and a run that cannot fit in memory is refused up front.
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <string>
#include <thread>
#include <vector>

#include "ensemble/ensemble.hpp"
#include "ensemble/memory.hpp"
#include "ensemble/replica.hpp"
#include "scene/input_error.hpp"
#include "serial/bytes.hpp"
#include "tests/ensemble/driven_scene.hpp"
#include "tests/ensemble/replica_bits.hpp"

namespace roughgas {
namespace {

using Clock = std::chrono::steady_clock;

Scene scene_of(int N, double f_dr, double sample, int samples) {
  return test::driven_scene(N, f_dr, sample, samples, 5, "stop");
}

using testing::bits;

// Runs `run` until it stops, with *stop raised after `after` from another thread.
bool run_until_stopped(ReplicaRun& run, std::chrono::microseconds after) {
  std::atomic<bool> stop{false};
  std::jthread raiser([&] {
    std::this_thread::sleep_for(after);
    stop = true;
  });
  return run.run(&stop, nullptr);
}

// f_dr = 1e12: ~1e11 kicks per collision. The stop flag is seen within milliseconds.
TEST(ReplicaStop, KickOnlyStretchesSeeTheStopFlag) {
  const Scene s = scene_of(64, 1e12, 10, 8);
  ReplicaRun run(s, 0);
  const auto t0 = Clock::now();
  EXPECT_FALSE(run_until_stopped(run, std::chrono::milliseconds(50)));
  EXPECT_LT(std::chrono::duration<double>(Clock::now() - t0).count(), 0.5);
  EXPECT_FALSE(run.finished());
}

// Stops every few milliseconds (inside equilibration, the rate probe and the sampling
// intervals), each followed by save and load: the result has the uninterrupted bits.
TEST(ReplicaStop, StopsAnywhereKeepTheBits) {
  for (const double f_dr : {20.0, 1e5}) {
    SCOPED_TRACE(f_dr);
    Scene s = scene_of(256, f_dr, f_dr > 100 ? 20 : 3000, 5);
    s.run.equilibrate = 0.5;  // plan_sampling measures the rate on a probe copy
    ReplicaRun whole(s, 0);
    ASSERT_TRUE(whole.run(nullptr, nullptr));
    ReplicaRun cut(s, 0);
    int stops = 0;
    while (!run_until_stopped(cut, std::chrono::microseconds(1500))) {
      ++stops;
      ByteWriter w;
      cut.save(w);
      ByteReader r(w.bytes());
      cut = ReplicaRun::load(s, r);
      ASSERT_LT(stops, 100000);
    }
    EXPECT_GT(stops, 3);
    EXPECT_TRUE(whole.result().ok());
    EXPECT_EQ(bits(whole.result()), bits(cut.result()));
  }
}

// Placing 10^5 disks at nu = 0.5 takes seconds (10^6: a minute): the stop flag ends it, and
// an ensemble interrupted then checkpoints the replica as not started.
TEST(ReplicaStop, PreparingTheInitialStateSeesTheStopFlag) {
  Scene s = scene_of(100000, 20, 10, 8);
  s.model.area_fraction = 0.5;
  std::atomic<bool> stop{false};
  std::jthread raiser([&] {
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
    stop = true;
  });
  const auto t0 = Clock::now();
  EXPECT_THROW(ReplicaRun(s, 0, &stop), engine::Stopped);
  EXPECT_LT(std::chrono::duration<double>(Clock::now() - t0).count(), 0.5);

  std::atomic<bool> interrupt{false};
  EnsembleOptions o;
  o.first = 0;
  o.last = 2;
  o.threads = 2;
  o.interrupt = &interrupt;
  std::jthread raiser2([&] {
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
    interrupt = true;
  });
  const auto t1 = Clock::now();
  const EnsembleRun run = run_ensemble(s, o);
  EXPECT_TRUE(run.interrupted);
  EXPECT_LT(std::chrono::duration<double>(Clock::now() - t1).count(), 0.8);
}

TEST(Memory, EstimateScalesWithNAndTheReplicasAtOnce) {
  Scene s = scene_of(1000000, 20, 10, 8);
  const auto one = estimate_ensemble_memory(s, 1, 16);
  const auto two = estimate_ensemble_memory(s, 2, 16);
  // Measured peak RSS of one replica at N = 10^6, nu = 0.3: ~250 MB; the estimate adds the
  // checkpoint copies written on an interrupt.
  EXPECT_GT(one.per_replica, 240'000'000u);
  EXPECT_LT(one.per_replica, 450'000'000u);
  EXPECT_EQ(two.total - one.total, one.per_replica);
  s.model.N = 1000;
  EXPECT_LT(estimate_ensemble_memory(s, 2, 16).total, 10'000'000u);
}

TEST(Memory, WhatCannotFitIsRefusedNamingTheBytes) {
  Scene s = scene_of(1000000000, 20, 10, 8);
  try {
    check_memory(s, 4, 16, AvailableMemory{8'000'000'000ull, "a test figure"});
    FAIL();
  } catch (const InputError& e) {
    const std::string m = e.what();
    EXPECT_EQ(m.rfind("system.N = 1000000000 needs about ", 0), 0u) << m;
    EXPECT_NE(m.find("4 replicas at once"), std::string::npos) << m;
    EXPECT_NE(m.find("only 8000000000 bytes (7.5 GiB) are available (a test figure)"),
              std::string::npos)
        << m;
    EXPECT_NE(m.find("--threads"), std::string::npos) << m;
  }
  s.model.N = 1000;
  EXPECT_NO_THROW(check_memory(s, 4, 16, AvailableMemory{8'000'000'000ull, "a test figure"}));
  // run_ensemble refuses before allocating anything.
  s.model.N = 1000000000;
  EnsembleOptions o;
  o.first = 0;
  o.last = 1;
  if (const auto avail = available_memory(); avail && avail->bytes < 100'000'000'000ull) {
    EXPECT_THROW(run_ensemble(s, o), InputError);
  }
}

}  // namespace
}  // namespace roughgas
