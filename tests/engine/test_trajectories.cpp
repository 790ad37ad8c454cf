// Trajectories are part of the engine's contract: a refactoring must not change one bit of
// them (same random stream use, same floating-point operation order). Each scene below is
// advanced and its state hashed: positions, velocities, spins, time, counters and the
// event statistics.
//
// The golden hashes were computed ONCE with the engine of revision d29a406 (before engine/
// was split by concept) on x86-64 with g++ 12 (SSE2 doubles, no FMA contraction); they are
// checked only there. A change of physics or of the random streams changes them on purpose:
// then recompute them (the test prints the new value) and say so in the commit.
// Alongside, every scene checks invariants that do not depend on the golden values:
// determinism, checkpoint round trips, momentum, energy balance and no overlap.
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <iterator>
#include <vector>

#include "engine/simulation.hpp"

using namespace roughgas::engine;

namespace {

struct Hash {
  std::uint64_t h = 1469598103934665603ull;  // FNV-1a, 64 bit
  void bytes(const void* p, std::size_t n) {
    const auto* b = static_cast<const unsigned char*>(p);
    for (std::size_t k = 0; k < n; ++k) {
      h ^= b[k];
      h *= 1099511628211ull;
    }
  }
  template <class T>
  void value(const T& v) {
    bytes(&v, sizeof v);
  }
  void doubles(const std::vector<double>& v) {
    value(static_cast<std::uint64_t>(v.size()));
    bytes(v.data(), v.size() * sizeof(double));
  }
};

// with_superseded: also the count of superseded calendar entries, which depends on the
// calendar's history and is not kept in checkpoints.
std::uint64_t state_hash(const Simulation& s, bool with_superseded = true) {
  Snapshot snap;
  s.snapshot(snap);
  Hash h;
  h.value(snap.time);
  h.value(snap.box);
  for (const auto* v : {&snap.x, &snap.y, &snap.vx, &snap.vy, &snap.omega}) h.doubles(*v);
  const Counters& c = s.counters();
  for (std::uint64_t v : {c.collisions, c.tc_collisions, c.cell_crossings, c.kicks}) h.value(v);
  h.value(c.dissipated);
  h.value(c.injected);
  const EngineStats e = s.stats();
  for (std::uint64_t v : {e.events, e.stale_events, e.rebases, e.renumbers}) h.value(v);
  if (with_superseded) h.value(e.superseded_entries);
  return h.h;
}

struct Scene {
  const char* name;
  Model model;
  std::uint64_t seed, stream;
  double t_first;            // advance(t_first) first (exercises reached_time)
  std::uint64_t collisions;  // then up to this many collisions
  std::uint64_t golden;      // state_hash afterwards with the engine of d29a406
};

Model base(int N, double r, double r_t) {
  Model m;
  m.N = N;
  m.area_fraction = 0.34;
  m.r = r;
  m.r_t = r_t;
  return m;
}

std::vector<Scene> scenes() {
  std::vector<Scene> v;
  {  // the paper's rough driven scene: rough, spin kicks
    Model m = base(11025, 0.1, 1.0);
    m.rotational = Driving{10.0, 10.0};
    v.push_back({"rough-driven-11025", m, 1, 0, 0.5, 300000, 0xeb8c84e3201e9a14ull});
  }
  {  // TC on top of it
    Model m = base(11025, 0.1, 1.0);
    m.rotational = Driving{10.0, 10.0};
    m.tc = 1e-5;
    v.push_back({"tc-11025", m, 2, 3, 0.5, 300000, 0x9a83b57e9656f54eull});
  }
  {  // smooth elastic: no effect at all; N = 20000 re-bases and renumbers mid-run
    v.push_back(
        {"smooth-elastic-20000", base(20000, 1.0, -1.0), 3, 1, 1.0, 800000, 0x20e2b025f417f18dull});
  }
  {  // translational kicks on smooth inelastic disks
    Model m = base(2000, 0.8, -1.0);
    m.translational = Driving{5.0, 0.05};
    v.push_back({"translational-2000", m, 4, 0, 2.0, 200000, 0x323600208916fb90ull});
  }
  {  // every effect at once
    Model m = base(3000, 0.5, 0.4);
    m.tc = 1e-4;
    m.rotational = Driving{3.0, 0.5};
    m.translational = Driving{2.0, 0.05};
    v.push_back({"all-effects-3000", m, 5, 7, 1.0, 200000, 0xa964c2b1f565aa86ull});
  }
  {  // rough free cooling (rotation coupled but undriven)
    v.push_back(
        {"rough-cooling-1000", base(1000, 0.9, 0.5), 6, 0, 1.0, 100000, 0x79e9a8a49e1991a0ull});
  }
  {  // N = 10^5: the prefetch pipeline runs, particles were renumbered at the start
    Model m = base(100000, 0.1, 1.0);
    m.rotational = Driving{10.0, 10.0};
    v.push_back({"rough-driven-100000", m, 7, 0, 0.05, 400000, 0x2e0b7ca8c2c78ae1ull});
  }
  return v;
}

void run(const Scene& sc, Simulation& s) {
  s.advance(sc.t_first);
  s.advance(1e300, sc.collisions);
}

TEST(Trajectories, GoldenHashesOfTheReferenceEngine) {
  for (const Scene& sc : scenes()) {
    Simulation s(sc.model, sc.seed, sc.stream);
    run(sc, s);
    const std::uint64_t h = state_hash(s);
    std::printf("%-22s collisions %8llu  hash 0x%016llxull\n", sc.name,
                static_cast<unsigned long long>(s.counters().collisions),
                static_cast<unsigned long long>(h));
#if defined(__x86_64__) && !defined(__FMA__)
    EXPECT_EQ(h, sc.golden) << sc.name;
#endif
  }
}

// Invariants that hold whatever the golden values: the same run twice is bit-identical, a
// checkpoint taken mid-run resumes bit-identically, the kicks keep zero net momentum, energy
// balances, and no disks overlap.
TEST(Trajectories, DeterministicResumableAndPhysical) {
  for (const Scene& sc : scenes()) {
    SCOPED_TRACE(sc.name);
    const double E0 = Simulation(sc.model, sc.seed, sc.stream).kinetic_energy();
    Simulation a(sc.model, sc.seed, sc.stream), b(sc.model, sc.seed, sc.stream);
    run(sc, a);
    b.advance(sc.t_first);
    b.advance(1e300, sc.collisions / 3);
    std::vector<std::byte> buf;
    b.save(buf);
    Simulation c = Simulation::load(buf);
    c.advance(1e300, sc.collisions);
    EXPECT_EQ(state_hash(a, false), state_hash(c, false));
    std::vector<std::byte> ba, bc;
    a.save(ba);
    c.save(bc);
    EXPECT_TRUE(ba == bc);

    EXPECT_EQ(a.counters().collisions, sc.collisions);
    EXPECT_GE(a.min_gap(), -1e-9);
    const Counters& k = a.counters();
    const double E = a.kinetic_energy();
    EXPECT_NEAR(E, E0 + k.injected - k.dissipated, 1e-8 * (E0 + k.injected));
    double px = 0, py = 0;
    for (double v : a.vx()) px += v;
    for (double v : a.vy()) py += v;
    EXPECT_NEAR(px, 0.0, 1e-8 * sc.model.N);
    EXPECT_NEAR(py, 0.0, 1e-8 * sc.model.N);
    if (sc.model.tc > 0) {
      EXPECT_GT(k.tc_collisions, 0u);
    }
    if (sc.model.rotational || sc.model.translational) {
      EXPECT_GT(k.kicks, 0u);
    }
  }
}

// advance() in bounded chunks of work (as a replica checking its stop flag runs it) must
// give the same bits as one call: the golden hash itself, whatever the chunk sizes, with a
// checkpoint taken right after a work-limit stop on the way.
AdvanceStatus chunked(Simulation& s, double t_end, std::uint64_t limit, std::size_t& k,
                      int& stops) {
  static constexpr std::uint64_t kSizes[] = {1, 2, 7, 1000, 4096, 12345};
  for (;;) {
    const AdvanceStatus st = s.advance(t_end, limit, kSizes[k++ % std::size(kSizes)]);
    if (st != AdvanceStatus::work_limit) return st;
    ++stops;
    EXPECT_LT(s.time(), t_end);
  }
}

TEST(Trajectories, WorkLimitedChunksGiveTheSameBits) {
  for (const Scene& sc : scenes()) {
    SCOPED_TRACE(sc.name);
    Simulation whole(sc.model, sc.seed, sc.stream);
    run(sc, whole);
    Simulation s(sc.model, sc.seed, sc.stream);
    std::size_t k = 0;
    int stops = 0;
    EXPECT_EQ(chunked(s, sc.t_first, UINT64_MAX, k, stops), AdvanceStatus::reached_time);
    EXPECT_EQ(chunked(s, 1e300, sc.collisions / 2, k, stops), AdvanceStatus::collision_limit);
    // A checkpoint right after a work-limit stop in the middle of the collisions.
    ASSERT_EQ(s.advance(1e300, sc.collisions, 333), AdvanceStatus::work_limit);
    std::vector<std::byte> buf;
    s.save(buf);
    Simulation r = Simulation::load(buf);
    EXPECT_EQ(chunked(s, 1e300, sc.collisions, k, stops), AdvanceStatus::collision_limit);
    EXPECT_EQ(chunked(r, 1e300, sc.collisions, k, stops), AdvanceStatus::collision_limit);
    EXPECT_GT(stops, 20);
    EXPECT_EQ(state_hash(s), state_hash(whole));
    EXPECT_EQ(state_hash(r, false), state_hash(whole, false));
#if defined(__x86_64__) && !defined(__FMA__)
    EXPECT_EQ(state_hash(s), sc.golden);
#endif
  }
}

// Kicks with no collision in between (f_dr = 1e12, the allowed maximum): one advance must
// still return after bounded work, a kick counting the N spins it touches.
TEST(Trajectories, WorkLimitBoundsKickOnlyStretches) {
  Model m = base(256, 0.5, 1.0);
  m.rotational = Driving{1e12, 1.0};
  Simulation s(m, 1, 0);
  const auto t0 = std::chrono::steady_clock::now();
  EXPECT_EQ(s.advance(1.0, UINT64_MAX, kWorkChunk), AdvanceStatus::work_limit);
  const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  EXPECT_LT(secs, 0.5);
  EXPECT_LE(s.counters().kicks, kWorkChunk / 256 + 1);
  EXPECT_GT(s.counters().kicks, 0u);
  EXPECT_LT(s.time(), 1.0);
  // The same stretch in one call and in chunks of one kick each: the same bits.
  Simulation a(m, 2, 0), b(m, 2, 0);
  const double t = 3000.5e-12;  // 3000 kicks
  EXPECT_EQ(a.advance(t), AdvanceStatus::reached_time);
  int calls = 0;
  while (b.advance(t, UINT64_MAX, 1) == AdvanceStatus::work_limit) ++calls;
  EXPECT_GE(calls, 3000);
  EXPECT_EQ(state_hash(a), state_hash(b));
  EXPECT_EQ(a.counters().kicks, 3000u);
}

}  // namespace
