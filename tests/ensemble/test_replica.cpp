// The replica's sampling (ensemble/replica.hpp): interval means that are exact time averages,
// snapshots uniform over the kick phase at any f_dr / Omega (or at the phase asked for),
// per-block shape data that sums to the totals, and its serialization.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <vector>

#include "ensemble/replica.hpp"
#include "serial/bytes.hpp"
#include "tests/engine/physics_laws.hpp"
#include "tests/ensemble/driven_scene.hpp"
#include "tests/ensemble/replica_bits.hpp"

namespace roughgas {
namespace {

Scene driven(int N, double f_dr, double sample, int samples) {
  return test::driven_scene(N, f_dr, sample, samples, 11, "replica");
}

ReplicaResult run_one(const Scene& s, int index = 0) {
  ReplicaRun run(s, index);
  EXPECT_TRUE(run.run(nullptr, nullptr));
  return run.result();
}

// A scene driven so that mean field gives T_rot = 1, at kick frequency f_dr.
Scene mean_field_driven(int N, double f_dr, double sample, int samples, int seed) {
  Scene s = driven(N, f_dr, sample, samples);
  const engine::laws::MeanField mf(s.model.r, s.model.r_t, s.model.q, s.model.area_fraction);
  const double H = mf.G * mf.Gamma();
  s.model.rotational = engine::Driving{f_dr, H / f_dr};
  s.model.T_rot0 = mf.T_rot_steady(H);
  s.model.T_tr0 = s.model.T_rot0 / mf.R_steady();
  s.model.tc = 1e-5;
  s.run.seed = static_cast<std::uint64_t>(seed);
  s.run.equilibrate = 20;
  return s;
}

// Elastic smooth disks conserve energy, so every interval's time average is T_tr exactly.
TEST(IntervalAverages, ConservedEnergyGivesTheSameAverageInEveryInterval) {
  Scene s = driven(200, 1.0, 20, 10);
  s.model.rotational.reset();
  s.model.r = 1.0;
  s.model.r_t = -1.0;
  s.model.T_tr0 = 0.7;
  ReplicaRun run(s, 0);
  ASSERT_TRUE(run.run(nullptr, nullptr));
  const auto& r = run.result();
  ASSERT_EQ(r.series.size(), 10u);
  for (const auto& p : r.series) EXPECT_NEAR(p.T_tr / 0.7, 1.0, 1e-11);
  EXPECT_NEAR(r.t_end - r.t_begin, 10 * r.sample_interval, 1e-9 * r.t_end);
}

// The kick cycle: with observe.phase = "time" the snapshots fall uniformly on the kick phase
// whether kicks are rarer or more frequent than collisions (Omega ~ 1.3 here).
TEST(KickPhase, TimeSnapshotsAreUniformOverTheKickPhase) {
  for (double f : {0.13, 1.0, 3.7, 60.0}) {
    std::vector<double> counts(kKickBins, 0.0);
    double total = 0;
    for (int rep = 0; rep < 4; ++rep) {
      const ReplicaResult r = run_one(mean_field_driven(64, f, 40, 200, 3), rep);
      ASSERT_TRUE(r.ok());
      ASSERT_EQ(r.kick_cycle.size(), static_cast<std::size_t>(kKickBins));
      for (int b = 0; b < kKickBins; ++b) {
        counts[static_cast<std::size_t>(b)] += static_cast<double>(r.kick_cycle[b].T_tr.count());
        total += static_cast<double>(r.kick_cycle[b].T_tr.count());
      }
    }
    ASSERT_EQ(total, 800.0);
    double chi2 = 0;
    for (double c : counts)
      chi2 += (c - total / kKickBins) * (c - total / kKickBins) / (total / kKickBins);
    // 7 degrees of freedom: P(chi2 > 24.3) = 0.001.
    EXPECT_LT(chi2, 24.3) << "f_dr " << f;
  }
}

struct PhaseMeans {
  double snapshot_T_rot = 0, snapshot_err = 0, time_T_rot = 0, time_err = 0;
};

// Per replica: the mean of the snapshots' instantaneous T_rot (all kick bins) and the exact time
// average; their ensemble means with the replica spread as error.
PhaseMeans means_of(const std::vector<ReplicaResult>& rs) {
  std::vector<double> snap, time;
  for (const auto& r : rs) {
    stats::Moments m;
    for (const auto& b : r.kick_cycle) m.merge(b.T_rot);
    snap.push_back(m.mean());
    time.push_back(r.T_rot.mean());
  }
  auto me = [](const std::vector<double>& v, double& mean, double& err) {
    stats::Moments m;
    for (double x : v) m.add(x);
    mean = m.mean();
    err = m.stddev() / std::sqrt(static_cast<double>(v.size()));
  };
  PhaseMeans p;
  me(snap, p.snapshot_T_rot, p.snapshot_err);
  me(time, p.time_T_rot, p.time_err);
  return p;
}

// Kicks rarer than collisions (f_dr ~ 0.1 Omega) make T_rot a sawtooth. Snapshots at uniform
// random phases are an unbiased estimate of its time average, so their mean agrees with the
// exact interval averages.
TEST(KickPhase, TimeSnapshotsAverageTheSawtooth) {
  std::vector<ReplicaResult> rs;
  for (int rep = 0; rep < 6; ++rep)
    rs.push_back(run_one(mean_field_driven(128, 0.13, 60, 120, 7), rep));
  const PhaseMeans p = means_of(rs);
  // The sawtooth exists: the kick bins differ by far more than their errors.
  stats::Moments first, last;
  for (const auto& r : rs) {
    first.merge(r.kick_cycle.front().T_rot);
    last.merge(r.kick_cycle.back().T_rot);
  }
  std::printf(
      "f_dr 0.13: snapshot T_rot %.4f(%.4f), time average %.4f(%.4f); just after a kick "
      "%.4f, just before %.4f\n",
      p.snapshot_T_rot, p.snapshot_err, p.time_T_rot, p.time_err, first.mean(), last.mean());
  EXPECT_GT(first.mean() - last.mean(), 10 * (first.standard_error() + last.standard_error()));
  EXPECT_NEAR(p.snapshot_T_rot, p.time_T_rot,
              3.5 * std::hypot(p.snapshot_err, p.time_err) + 1e-3 * p.time_T_rot);
}

// A fixed phase needs a kick in every interval: the intervals are whole kick periods, and the
// kick cycle (a "time" phase table) is not kept.
TEST(KickPhase, FixedPhaseIntervalsAreWholeKickPeriods) {
  for (auto phase : {SnapshotPhase::after_kick, SnapshotPhase::before_kick, SnapshotPhase::mid}) {
    for (double f : {0.13, 60.0}) {
      Scene s = mean_field_driven(64, f, 40, 20, 5);
      s.observe.phase = phase;
      const ReplicaResult r = run_one(s);
      ASSERT_TRUE(r.ok());
      const double periods = r.sample_interval * f;
      EXPECT_GE(periods, 0.999);
      EXPECT_NEAR(periods, std::round(periods), 1e-9 * periods);
      EXPECT_TRUE(r.kick_cycle.empty());
      EXPECT_EQ(r.omega_scaled.count(), 20u * 64u);
    }
  }
}

TEST(ShapeBlocks, CountFollowsSamples) {
  EXPECT_EQ(shape_block_count(1), 1);
  EXPECT_EQ(shape_block_count(3), 1);
  EXPECT_EQ(shape_block_count(4), 2);
  EXPECT_EQ(shape_block_count(15), 7);
  EXPECT_EQ(shape_block_count(16), kShapeBlocks);
  EXPECT_EQ(shape_block_count(1000), kShapeBlocks);
}

// The blocks partition the snapshots: histogram counts add up exactly, moments merge to the
// totals (count exactly, mean and variance to rounding), each block holds its share.
TEST(ShapeBlocks, BlocksSumToTheTotals) {
  for (int samples : {5, 20}) {
    const Scene s = driven(64, 3.0, 10, samples);
    const ReplicaResult r = run_one(s);
    ASSERT_TRUE(r.ok());
    ASSERT_EQ(r.shape_blocks.size(), static_cast<std::size_t>(shape_block_count(samples)));
    ASSERT_TRUE(r.h_omega && r.h_v);
    std::vector<std::uint64_t> ho(r.h_omega->counts().size(), 0), hv(r.h_v->counts().size(), 0);
    stats::Moments mo, mv;
    for (const auto& b : r.shape_blocks) {
      ASSERT_TRUE(b.h_omega && b.h_v);
      EXPECT_GT(b.omega_scaled.count(), 0u);
      for (std::size_t k = 0; k < ho.size(); ++k) ho[k] += b.h_omega->counts()[k];
      for (std::size_t k = 0; k < hv.size(); ++k) hv[k] += b.h_v->counts()[k];
      mo.merge(b.omega_scaled);
      mv.merge(b.v_scaled);
    }
    EXPECT_EQ(ho, r.h_omega->counts());
    EXPECT_EQ(hv, r.h_v->counts());
    EXPECT_EQ(mo.count(), r.omega_scaled.count());
    EXPECT_EQ(mv.count(), r.v_scaled.count());
    EXPECT_EQ(mo.count(), static_cast<std::uint64_t>(samples) * 64u);
    EXPECT_NEAR(mo.variance(), r.omega_scaled.variance(), 1e-12);
    EXPECT_NEAR(mv.kurtosis(), r.v_scaled.kurtosis(), 1e-9);
  }
}

TEST(ShapeBlocks, SerializedAndRestored) {
  const ReplicaResult r = run_one(driven(64, 3.0, 10, 20));
  const auto b = testing::bits(r);
  ByteReader rd(b);
  const ReplicaResult back = read_result(rd);
  EXPECT_TRUE(rd.done());
  ASSERT_EQ(back.shape_blocks.size(), r.shape_blocks.size());
  EXPECT_EQ(testing::bits(back), b);
}

}  // namespace
}  // namespace roughgas
