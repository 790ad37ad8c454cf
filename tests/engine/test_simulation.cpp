// Mechanics of the engine: determinism, checkpoints, limits, small and dense systems.
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <cstring>
#include <stdexcept>
#include <string>

#include "engine/simulation.hpp"
#include "serial/bytes.hpp"

using namespace roughgas::engine;

namespace {

Model rough_driven(int N, double nu = 0.34) {
  Model m;
  m.N = N;
  m.area_fraction = nu;
  m.r = 0.5;
  m.r_t = 1.0;
  m.tc = 1e-4;
  m.rotational = Driving{1.5, 0.2};
  return m;
}

Model smooth_elastic(int N, double nu = 0.34) {
  Model m;
  m.N = N;
  m.area_fraction = nu;
  return m;
}

// Bitwise comparison of two states.
bool same_bits(const std::vector<double>& a, const std::vector<double>& b) {
  if (a.size() != b.size()) return false;
  return a.empty() || std::memcmp(a.data(), b.data(), a.size() * sizeof(double)) == 0;
}
void expect_identical(const Simulation& a, const Simulation& b) {
  Snapshot sa, sb;
  a.snapshot(sa);
  b.snapshot(sb);
  EXPECT_EQ(std::memcmp(&sa.time, &sb.time, sizeof(double)), 0);
  EXPECT_TRUE(same_bits(sa.x, sb.x));
  EXPECT_TRUE(same_bits(sa.y, sb.y));
  EXPECT_TRUE(same_bits(sa.vx, sb.vx));
  EXPECT_TRUE(same_bits(sa.vy, sb.vy));
  EXPECT_TRUE(same_bits(sa.omega, sb.omega));
  EXPECT_EQ(a.counters().collisions, b.counters().collisions);
  EXPECT_EQ(a.counters().tc_collisions, b.counters().tc_collisions);
  EXPECT_EQ(a.counters().cell_crossings, b.counters().cell_crossings);
  EXPECT_EQ(a.counters().kicks, b.counters().kicks);
  EXPECT_EQ(std::memcmp(&a.counters().dissipated, &b.counters().dissipated, 8), 0);
  EXPECT_EQ(std::memcmp(&a.counters().injected, &b.counters().injected, 8), 0);
  // The full internal state too: checkpoints of both must be byte-identical.
  std::vector<std::byte> ca, cb;
  a.save(ca);
  b.save(cb);
  EXPECT_TRUE(ca == cb);
}

TEST(Simulation, SameSeedIsBitIdenticalAndChunkingDoesNotMatter) {
  Model m = rough_driven(300);
  m.translational = Driving{0.7, 0.05};
  Simulation a(m, 0, 3), b(m, 0, 3);
  a.advance(40.0);
  for (int k = 1; k <= 8; ++k) b.advance(5.0 * k);
  EXPECT_GT(a.counters().collisions, 5000u);
  expect_identical(a, b);
}

TEST(Simulation, DifferentStreamOrSeedDiffers) {
  const Model m = rough_driven(200);
  Simulation a(m, 7, 0), b(m, 7, 1), c(m, 8, 0);
  Snapshot sa, sb, sc;
  a.snapshot(sa);
  b.snapshot(sb);
  c.snapshot(sc);
  EXPECT_FALSE(same_bits(sa.x, sb.x));
  EXPECT_FALSE(same_bits(sa.vx, sb.vx));
  EXPECT_FALSE(same_bits(sa.x, sc.x));
}

TEST(Simulation, SaveLoadMidRunContinuesBitIdentically) {
  for (bool translational : {false, true}) {
    Model m = rough_driven(400);
    if (translational) m.translational = Driving{0.5, 0.05};
    Simulation ref(m, 11, 2), part(m, 11, 2);
    ref.advance(30.0);
    part.advance(12.345);
    std::vector<std::byte> buf;
    part.save(buf);
    Simulation resumed = Simulation::load(buf);
    expect_identical(part, resumed);
    resumed.advance(30.0);
    expect_identical(ref, resumed);
  }
}

TEST(Simulation, CorruptOrTruncatedCheckpointThrows) {
  Simulation s(rough_driven(100), 1, 1);
  s.advance(2.0);
  std::vector<std::byte> buf;
  s.save(buf);
  EXPECT_NO_THROW(Simulation::load(buf));
  EXPECT_THROW(Simulation::load(std::span<const std::byte>()), std::runtime_error);
  for (std::size_t cut : {std::size_t{3}, std::size_t{20}, buf.size() / 2, buf.size() - 1}) {
    EXPECT_THROW(Simulation::load(std::span<const std::byte>(buf.data(), cut)), std::runtime_error);
  }
  for (std::size_t at :
       {std::size_t{0}, std::size_t{9}, std::size_t{40}, buf.size() / 3, buf.size() - 1}) {
    auto bad = buf;
    bad[at] ^= std::byte{0x10};
    EXPECT_THROW(Simulation::load(bad), std::runtime_error) << "flipped byte " << at;
  }
  auto longer = buf;
  longer.push_back(std::byte{0});
  EXPECT_THROW(Simulation::load(longer), std::runtime_error);
}

// A checkpoint of another format version is refused by name: the old engine's own format
// (8-byte tag "RGASENG1", version 3, FNV-1a) and a serial/ frame of a newer version.
TEST(Simulation, CheckpointOfAnotherVersionIsRefused) {
  Simulation s(rough_driven(50), 1, 1);
  std::vector<std::byte> buf;
  s.save(buf);
  auto expect_unknown_version = [](std::span<const std::byte> bytes) {
    try {
      Simulation::load(bytes);
      ADD_FAILURE() << "loaded";
    } catch (const std::runtime_error& e) {
      EXPECT_NE(std::string(e.what()).find("unknown version"), std::string::npos) << e.what();
    }
  };
  std::vector<std::byte> old(buf.size() + 12, std::byte{0});
  const char tag[8] = {'R', 'G', 'A', 'S', 'E', 'N', 'G', '1'};
  const std::uint32_t v3 = 3;
  std::memcpy(old.data(), tag, 8);
  std::memcpy(old.data() + 8, &v3, 4);
  expect_unknown_version(old);
  // The same payload framed as version 4 (before the energy integrals) and as version 6.
  const auto payload = roughgas::unframe("roughgas-engine", 5, buf);
  expect_unknown_version(roughgas::frame("roughgas-engine", 4, payload));
  expect_unknown_version(roughgas::frame("roughgas-engine", 6, payload));
  // And a foreign file is not an engine checkpoint at all.
  EXPECT_THROW(Simulation::load(roughgas::frame("roughgas-replicas", 5, payload)),
               std::runtime_error);
}

TEST(Simulation, NoRotationKeepsOmegaEmpty) {
  Model m = smooth_elastic(100);
  m.r = 0.8;
  Simulation s(m, 1, 0);
  s.advance(5.0);
  EXPECT_TRUE(s.omega().empty());
  EXPECT_EQ(s.T_rot(), 0.0);
  Snapshot snap;
  s.snapshot(snap);
  EXPECT_TRUE(snap.omega.empty());
  // Smooth but spin-driven: spins exist, never couple.
  m.rotational = Driving{1.0, 1.0};
  Simulation d(m, 1, 0);
  EXPECT_EQ(d.omega().size(), 100u);
}

TEST(Simulation, RejectsImpossibleDensities) {
  EXPECT_THROW(Simulation(smooth_elastic(100, kClosePacking), 1, 0), std::invalid_argument);
  EXPECT_THROW(Simulation(smooth_elastic(100, 0.95), 1, 0), std::invalid_argument);
  EXPECT_THROW(Simulation(smooth_elastic(100, 0.0), 1, 0), std::invalid_argument);
  EXPECT_THROW(Simulation(smooth_elastic(0, 0.3), 1, 0), std::invalid_argument);
}

TEST(Simulation, CollisionLimitAndTimeSemantics) {
  Simulation s(smooth_elastic(200), 5, 0);
  EXPECT_EQ(s.advance(1e9, 1234), AdvanceStatus::collision_limit);
  EXPECT_EQ(s.counters().collisions, 1234u);
  const double t = s.time();
  EXPECT_GT(t, 0.0);
  EXPECT_EQ(s.advance(1e9, 1234), AdvanceStatus::collision_limit);
  EXPECT_EQ(s.time(), t);
  EXPECT_EQ(s.advance(t + 0.5), AdvanceStatus::reached_time);
  EXPECT_EQ(s.time(), t + 0.5);
}

TEST(Simulation, SmallSystemsRun) {
  for (int N : {2, 3}) {
    for (double nu : {0.34, 0.5}) {
      Model m = rough_driven(N, nu);
      Simulation s(m, 3, 0);
      EXPECT_GE(s.min_gap(), 0.0);
      for (int k = 1; k <= 20; ++k) {
        const auto st = s.advance(50.0 * k);
        EXPECT_EQ(st, AdvanceStatus::reached_time);
        EXPECT_GE(s.min_gap(), -1e-9) << "N=" << N << " nu=" << nu;
      }
      EXPECT_GT(s.counters().collisions, 0u) << "N=" << N << " nu=" << nu;
      EXPECT_GT(s.counters().kicks, 0u);
    }
  }
}

TEST(Simulation, DenseLatticeStartRuns) {
  for (double nu : {0.7, 0.8}) {
    Simulation s(smooth_elastic(1000, nu), 1, 0);
    EXPECT_GE(s.min_gap(), 0.0) << nu;
    const double E0 = s.kinetic_energy();
    s.advance(1e9, 50000);
    EXPECT_GE(s.min_gap(), -1e-9) << nu;
    EXPECT_NEAR(s.kinetic_energy() / E0, 1.0, 1e-10);
  }
}

TEST(Simulation, InitialTemperaturesAndMomentum) {
  Model m = rough_driven(500);
  m.T_tr0 = 0.7;
  m.T_rot0 = 2.5;
  Simulation s(m, 9, 4);
  EXPECT_NEAR(s.T_tr(), 0.7, 1e-12);
  EXPECT_NEAR(s.T_rot(), 2.5, 1e-12);
  double px = 0, py = 0;
  for (double v : s.vx()) px += v;
  for (double v : s.vy()) py += v;
  EXPECT_NEAR(px, 0.0, 1e-10);
  EXPECT_NEAR(py, 0.0, 1e-10);
  EXPECT_GE(s.min_gap(), 0.0);
}

// Renumbering and many re-basings keep energy and correctness (N = 20000 renumbers).
// Tracked images (Simulation::track_images, for the MSD): the unwrapped position differs from
// the wrapped one by whole box sides and moves by v dt in free flight, across the box edges
// too; tracking changes nothing else, and a checkpoint keeps it bit for bit.
TEST(Simulation, UnwrappedPositionsAreContinuousAcrossTheBoxEdges) {
  const Model m = smooth_elastic(200, 0.05);
  Simulation a(m, 4, 1), plain(m, 4, 1);
  a.advance(3.0);
  plain.advance(3.0);
  EXPECT_FALSE(a.tracks_images());
  a.track_images();
  EXPECT_TRUE(a.tracks_images());
  Snapshot s0, s1;
  a.snapshot(s0);
  const double L = s0.box;
  int wraps = 0;
  for (int step = 1; step <= 200; ++step) {
    a.advance(3.0 + 0.5 * step);
    a.snapshot(s1);
    for (std::size_t k = 0; k < s1.x.size(); ++k) {
      const double images = (s1.ux[k] - s1.x[k]) / L;
      EXPECT_NEAR(images, std::round(images), 1e-9);
      if (s1.vx[k] == s0.vx[k] && s1.vy[k] == s0.vy[k]) {  // no collision in between
        EXPECT_NEAR(s1.ux[k] - s0.ux[k], s0.vx[k] * 0.5, 1e-9);
        EXPECT_NEAR(s1.uy[k] - s0.uy[k], s0.vy[k] * 0.5, 1e-9);
        if (std::abs(s1.x[k] - s0.x[k]) > 0.5 * L || std::abs(s1.y[k] - s0.y[k]) > 0.5 * L) ++wraps;
      }
    }
    std::swap(s0, s1);
  }
  EXPECT_GT(wraps, 10);  // the law was checked across the edges
  plain.advance(103.0);
  Snapshot sp;
  plain.snapshot(sp);
  EXPECT_TRUE(same_bits(s0.x, sp.x));  // tracking changes no other bit
  EXPECT_TRUE(same_bits(s0.vx, sp.vx));
  EXPECT_TRUE(sp.ux.empty());
  // Through a checkpoint, the same bits.
  std::vector<std::byte> buf;
  a.save(buf);
  Simulation r = Simulation::load(buf);
  EXPECT_TRUE(r.tracks_images());
  a.advance(150.0);
  r.advance(150.0);
  expect_identical(a, r);
  Snapshot sa, sr;
  a.snapshot(sa);
  r.snapshot(sr);
  EXPECT_TRUE(same_bits(sa.ux, sr.ux));
  EXPECT_TRUE(same_bits(sa.uy, sr.uy));
  // Off, a checkpoint holds no images: the bytes of before images existed.
  std::vector<std::byte> pb;
  plain.save(pb);
  EXPECT_FALSE(Simulation::load(pb).tracks_images());
}

TEST(Simulation, RebaseAndRenumberKeepPhysics) {
  Simulation s(smooth_elastic(20000), 2, 0);
  s.track_images();  // images follow their particles through the renumbering
  Snapshot s0;
  s.snapshot(s0);
  const double E0 = s.kinetic_energy();
  s.advance(1e9, 400000);
  EXPECT_GE(s.stats().rebases, 1u);
  EXPECT_GE(s.stats().renumbers, 1u);
  {
    // 40 collisions per particle move a disk a few radii: an image count left with the
    // wrong particle would show as a jump of a box side (L = 430).
    Snapshot s1;
    s.snapshot(s1);
    std::vector<double> x0(s0.x.size()), y0(s0.x.size());
    for (std::size_t k = 0; k < s0.x.size(); ++k)
      x0[static_cast<std::size_t>(s0.id[k])] = s0.ux[k],
      y0[static_cast<std::size_t>(s0.id[k])] = s0.uy[k];
    double worst = 0;
    for (std::size_t k = 0; k < s1.x.size(); ++k) {
      const auto i = static_cast<std::size_t>(s1.id[k]);
      worst = std::max(worst, std::hypot(s1.ux[k] - x0[i], s1.uy[k] - y0[i]));
    }
    EXPECT_LT(worst, 0.25 * s1.box);
  }
  EXPECT_NEAR(s.kinetic_energy() / E0, 1.0, 1e-11);
  EXPECT_GE(s.min_gap(), -1e-9);
  std::vector<std::byte> buf;
  s.save(buf);
  Simulation r = Simulation::load(buf);
  s.advance(1e9, 500000);
  r.advance(1e9, 500000);
  expect_identical(s, r);

  Simulation small(smooth_elastic(50), 2, 0);
  small.advance(1e9, 200000);
  EXPECT_GE(small.stats().rebases, 10u);
  EXPECT_NEAR(small.kinetic_energy() / (50.0), 1.0, 1e-11);
  EXPECT_GE(small.min_gap(), -1e-9);
}

}  // namespace
