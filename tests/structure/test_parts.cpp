// The parts of the structure module on inputs whose answer is known exactly.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <set>
#include <sstream>
#include <string>

#include "engine/simulation.hpp"
#include "serial/bytes.hpp"
#include "structure/neighbours.hpp"
#include "structure/observables.hpp"

namespace roughgas::structure {
namespace {

TEST(Parts, PairSearchFindsEveryPairOnceLikeBruteForce) {
  std::mt19937_64 rng(3);
  for (double L : {7.0, 40.0, 41.3}) {
    std::uniform_real_distribution<double> u(0, L);
    std::vector<double> x(600), y(600);
    for (std::size_t i = 0; i < x.size(); ++i) x[i] = u(rng), y[i] = u(rng);
    const double rmax = 2.5;
    std::set<std::pair<std::size_t, std::size_t>> brute, grid;
    for (std::size_t i = 0; i < x.size(); ++i)
      for (std::size_t j = i + 1; j < x.size(); ++j) {
        double dx = std::remainder(x[i] - x[j], L), dy = std::remainder(y[i] - y[j], L);
        if (dx * dx + dy * dy < rmax * rmax) brute.insert({i, j});
      }
    std::size_t calls = 0;
    for_pairs(x, y, L, rmax, [&](std::size_t i, std::size_t j, double dx, double dy, double r2) {
      ++calls;
      EXPECT_NEAR(dx * dx + dy * dy, r2, 1e-12);
      EXPECT_NEAR(std::remainder(x[i] - x[j] - dx, L), 0.0, 1e-9);
      grid.insert({std::min(i, j), std::max(i, j)});
    });
    EXPECT_EQ(calls, grid.size()) << "a pair visited twice, L = " << L;
    EXPECT_EQ(grid, brute) << "L = " << L;
  }
}

TEST(Parts, ContactValueExtrapolatesAQuadraticExactly) {
  std::vector<double> g(PairCorrelation::bins());
  for (std::size_t k = 0; k < g.size(); ++k) {
    const double u = PairCorrelation::r_of(k) - 2.0;
    g[k] = 1.9 - 3.0 * u + 7.0 * u * u;
  }
  EXPECT_NEAR(PairCorrelation::contact_value(g), 1.9, 1e-9);
}

engine::Snapshot boxed(double L, std::vector<double> x, std::vector<double> y) {
  engine::Snapshot s;
  s.box = L;
  s.x = std::move(x);
  s.y = std::move(y);
  const auto n = s.x.size();
  s.vx.assign(n, 0.0);
  s.vy.assign(n, 0.0);
  for (std::size_t k = 0; k < n; ++k) s.id.push_back(static_cast<std::int32_t>(k));
  return s;
}

TEST(Parts, ClustersJoinDisksCloserThanTheGap) {
  // A chain of three (gaps 0.05, 0.09, across the periodic boundary), a pair at gap 0.11
  // (not joined), one lone disk.
  const double L = 50;
  auto s = boxed(L, {0.5, 48.45, 46.36, 20, 22.11, 35}, {10, 10, 10, 20, 20, 40});
  ContactClusters c;
  c.add(s);
  EXPECT_EQ(c.counts()[0], 3u);  // singles: the pair's two and the lone one
  EXPECT_EQ(c.counts()[2], 1u);  // one triple
  EXPECT_NEAR(c.mean_size_series()[0], (9.0 + 3.0) / 6.0, 1e-12);
  EXPECT_NEAR(c.largest_series()[0], 0.5, 1e-12);
}

TEST(Parts, StructureFactorOfAPlaneWaveAndNumberFluctuationsOfALattice) {
  // 400 disks on a square lattice of spacing 2.5 (L = 50): S = N at the lattice's own
  // wave vectors (|m| = 20 is beyond kMMax) and 0 at every other k <= kMMax; every sub-box
  // of side L/m with m dividing 20 holds exactly N/m^2.
  std::vector<double> x, y;
  for (int i = 0; i < 20; ++i)
    for (int j = 0; j < 20; ++j) x.push_back(2.5 * i + 0.3), y.push_back(2.5 * j + 0.3);
  auto s = boxed(50, x, y);
  StructureFactor S;
  S.add(s);
  for (std::size_t k = 0; k < S.curve().bins(); ++k) EXPECT_NEAR(S.curve().mean(k), 0.0, 1e-9);
  NumberFluctuations nf(50);
  nf.add(s);
  for (std::size_t k = 0; k < nf.divisions().size(); ++k)
    if (20 % nf.divisions()[k] == 0) {
      EXPECT_NEAR(nf.curve().mean(k), 0.0, 1e-12);
    }
}

TEST(Parts, StableIdsFollowEachDiskThroughRenumberingAndCheckpoints) {
  engine::Model m;
  m.N = 20000;  // the engine renumbers by cell from N = 20000 on
  m.area_fraction = 0.3;
  m.r = 1.0;
  m.r_t = -1.0;
  engine::Simulation sim(m, 5, 0);
  engine::Snapshot a, b;
  std::uint64_t chunk = 0;
  while (sim.stats().renumbers == 0) {
    sim.snapshot(a);
    sim.advance(std::numeric_limits<double>::infinity(), sim.counters().collisions + 1000);
    ASSERT_LT(++chunk, 2000u) << "no renumbering";
  }
  sim.snapshot(b);
  const double dt = b.time - a.time, L = b.box;
  std::vector<std::size_t> at(m.N);
  for (std::size_t k = 0; k < b.id.size(); ++k) at[static_cast<std::size_t>(b.id[k])] = k;
  std::set<std::int32_t> ids(b.id.begin(), b.id.end());
  EXPECT_EQ(ids.size(), static_cast<std::size_t>(m.N));
  // A disk that did not collide in the chunk kept its velocity and moved by v dt.
  int followed = 0, slot_same = 0;
  for (std::size_t k = 0; k < a.id.size(); ++k) {
    const std::size_t j = at[static_cast<std::size_t>(a.id[k])];
    if (a.vx[k] != b.vx[j] || a.vy[k] != b.vy[j]) continue;
    EXPECT_NEAR(std::remainder(a.x[k] + a.vx[k] * dt - b.x[j], L), 0.0, 1e-8);
    EXPECT_NEAR(std::remainder(a.y[k] + a.vy[k] * dt - b.y[j], L), 0.0, 1e-8);
    ++followed;
    slot_same += j == k;
  }
  EXPECT_GT(followed, m.N * 8 / 10);
  EXPECT_LT(slot_same, m.N / 2);  // renumbering did move most disks to other slots
  // A checkpoint keeps the ids.
  std::vector<std::byte> bytes;
  sim.save(bytes);
  auto back = engine::Simulation::load(bytes);
  engine::Snapshot c;
  back.snapshot(c);
  EXPECT_EQ(c.id, b.id);
}

TEST(Parts, StructureDataRoundTripsAndWritesExtendedXyz) {
  auto s = boxed(20, {1, 5, 9, 14}, {1, 6, 2, 15});
  s.time = 2.5;
  StructureData d;
  Requests q;
  for (const auto& o : kObservables)
    if (o.id != Observable::msd) q.on.set(o.id, true);  // msd: the snapshot has no ux, uy
  q.trajectory_frames = 3;
  d.start(q, 20, 1.0, 1.0, 2.5);
  d.add_snapshot(s);
  ByteWriter w;
  write(w, d);
  ByteReader r(w.bytes());
  const auto e = read_structure(r);
  EXPECT_TRUE(r.done());
  ByteWriter w2;
  write(w2, e);
  EXPECT_EQ(w.bytes(), w2.bytes());
  ASSERT_TRUE(e.trajectory);
  ASSERT_EQ(e.trajectory->frames().size(), 1u);
  std::ostringstream out;
  write_extended_xyz(out, e.trajectory->frames());
  std::istringstream in(out.str());
  std::string line;
  std::getline(in, line);
  EXPECT_EQ(line, "4");
  std::getline(in, line);
  EXPECT_NE(line.find("Lattice=\"20 0 0 0 20 0 0 0 2\""), std::string::npos) << line;
  // The columns of snapshot.xyz (species first, omega_z), with the stable id; OVITO's Origin.
  EXPECT_NE(line.find("Origin=\"0 0 -1\""), std::string::npos) << line;
  EXPECT_NE(line.find("Properties=species:S:1:id:I:1:pos:R:3:velo:R:3:radius:R:1:omega_z:R:1"),
            std::string::npos)
      << line;
  int rows = 0;
  while (std::getline(in, line)) {
    ++rows;
    std::istringstream fields(line);
    std::string species;
    int id = -1;
    double x, y, z, vx, vy, vz, radius, omega;
    ASSERT_TRUE(fields >> species >> id >> x >> y >> z >> vx >> vy >> vz >> radius >> omega)
        << line;
    EXPECT_EQ(species, "D");
    EXPECT_EQ(radius, 1.0);
  }
  EXPECT_EQ(rows, 4);
  // Nothing asked: nothing kept.
  StructureData none;
  none.start(Requests{}, 20, 1.0, 1.0, 0.0);
  EXPECT_TRUE(none.empty());
}

}  // namespace
}  // namespace roughgas::structure
