// The structure observables inside a replica (ensemble/replica.cpp): off, nothing is kept;
// on, the trajectory and every other result are bit-identical (the extra stops for lags and
// frames do not change it), and a stopped-and-resumed replica gives the same bits.
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <thread>

#include "ensemble/replica.hpp"
#include "serial/bytes.hpp"
#include "tests/ensemble/driven_scene.hpp"

namespace roughgas {
namespace {

Scene driven() {
  Scene s = test::driven_scene(400, 5.0, 60, 20, 3, "hooks");
  s.model.tc = 1e-5;
  s.run.equilibrate = 10;
  return s;
}

ReplicaResult run_one(const Scene& s) {
  ReplicaRun run(s, 0);
  EXPECT_TRUE(run.run(nullptr, nullptr));
  return run.result();
}

std::vector<std::byte> bytes_of_series(const ReplicaResult& r) {
  std::vector<std::byte> b(r.series.size() * sizeof(SeriesPoint));
  if (!b.empty()) std::memcpy(b.data(), r.series.data(), b.size());
  return b;
}

TEST(ReplicaHooks, OffKeepsNothingOnChangesNoOtherBit) {
  const Scene off = driven();
  Scene on = off;
  for (const auto& o : structure::kObservables)  // every registry observable
    on.observe.observables.set(o.id, true);
  on.observe.trajectory = TrajectoryParams{0.5, 6, 1};
  const auto a = run_one(off), b = run_one(on);
  EXPECT_TRUE(a.structure.empty());
  EXPECT_FALSE(b.structure.empty());
  EXPECT_EQ(bytes_of_series(a), bytes_of_series(b));
  EXPECT_EQ(a.collisions, b.collisions);
  EXPECT_EQ(a.omega_scaled.to_array(), b.omega_scaled.to_array());
  // Everything asked for was measured.
  ASSERT_TRUE(b.structure.g && b.structure.S && b.structure.vcorr && b.structure.acf &&
              b.structure.coll && b.structure.msd && b.structure.trajectory);
  EXPECT_EQ(b.structure.on(), on.observe.observables);
  EXPECT_EQ(b.structure.g->contact_series().size(), 20u);
  EXPECT_GT(b.structure.acf->velocity().n, 0u);
  EXPECT_EQ(b.structure.trajectory->frames().size(), 6u);
  // Every collision of the sampled span after the first snapshot is logged, each once.
  EXPECT_GT(b.structure.coll->log().n, 0u);
  EXPECT_LE(b.structure.coll->log().n, b.collisions);
  // The result round-trips through the replica format.
  ByteWriter w;
  write_result(w, b);
  ByteReader rd(w.bytes());
  const auto c = read_result(rd);
  ByteWriter w2;
  write_result(w2, c);
  EXPECT_EQ(w.bytes(), w2.bytes());
}

TEST(ReplicaHooks, StopAndResumeGivesTheSameBits) {
  Scene on = driven();
  using structure::Observable;
  on.observe.observables = structure::ObservableSet{}
                               .with(Observable::structure)
                               .with(Observable::autocorrelation)
                               .with(Observable::collisions)
                               .with(Observable::msd);  // images through the checkpoints
  const auto whole = run_one(on);
  // Stopped by another thread after a few milliseconds, saved, loaded and continued, again
  // and again: where it stops must not matter.
  ReplicaRun run(on, 0);
  int pieces = 0;
  for (;;) {
    std::atomic<bool> stop{false};
    std::thread t([&] {
      std::this_thread::sleep_for(std::chrono::milliseconds(3));
      stop = true;
    });
    const bool done = run.run(&stop, nullptr);
    t.join();
    if (done) break;
    ByteWriter w;
    run.save(w);
    ByteReader r(w.bytes());
    run = ReplicaRun::load(on, r);
    ASSERT_LT(++pieces, 100000) << "did not finish";
  }
  std::printf("finished after %d stops\n", pieces);
  ByteWriter a, b;
  auto r = run.result();
  r.cpu_s = whole.cpu_s;
  write_result(a, whole);
  write_result(b, r);
  EXPECT_EQ(a.bytes(), b.bytes());
}

}  // namespace
}  // namespace roughgas
