// The replica's sampling (ensemble/replica.hpp): per-block shape data that sums to the totals,
// and its serialization.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <vector>

#include "ensemble/replica.hpp"
#include "serial/bytes.hpp"
#include "tests/ensemble/replica_bits.hpp"

namespace roughgas {
namespace {

Scene driven(int N, double f_dr, double sample, int samples) {
  Scene s;
  s.name = "replica";
  s.model.N = N;
  s.model.area_fraction = 0.3;
  s.model.r = 0.5;
  s.model.r_t = 1.0;
  s.model.rotational = engine::Driving{f_dr, 1.0};
  s.run.replicas = 1;
  s.run.seed = 11;
  s.run.equilibrate = 5;
  s.run.sample = sample;
  s.run.samples = samples;
  s.observe.bins = 20;
  return s;
}

ReplicaResult run_one(const Scene& s, int index = 0) {
  ReplicaRun run(s, index);
  EXPECT_TRUE(run.run(nullptr, nullptr));
  return run.result();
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
