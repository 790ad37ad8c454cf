// initial.configuration: a run starts exactly where the file says.
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <tuple>
#include <vector>

#include "engine/initial_state.hpp"
#include "engine/simulation.hpp"
#include "scene/parse.hpp"

namespace roughgas {
namespace {

namespace fs = std::filesystem;

const std::string kScene =
    "[system]\nN = 64\narea_fraction = 0.34\n[collision]\nr = 0.5\nr_t = 1.0\n"
    "[run]\nreplicas = 2\nequilibrate = 5\nsample = 10\nsamples = 8\n";

using Disk = std::array<double, 5>;
std::vector<Disk> disks(const engine::Snapshot& s) {
  std::vector<Disk> d;
  for (std::size_t i = 0; i < s.x.size(); ++i)
    d.push_back({s.x[i], s.y[i], s.vx[i], s.vy[i], s.omega.empty() ? 0.0 : s.omega[i]});
  std::sort(d.begin(), d.end());
  return d;
}

// The columns of snapshot.xyz, 17 digits.
void write_xyz(const fs::path& p, const engine::Snapshot& s, bool velocities) {
  std::ofstream o(p);
  char line[512];
  o << s.x.size() << "\n";
  std::snprintf(line, sizeof line,
                "Lattice=\"%.17g 0 0 0 %.17g 0 0 0 2\" Properties=species:S:1:pos:R:3%s:radius:R:"
                "1:omega_z:R:1 pbc=\"T T F\"\n",
                s.box, s.box, velocities ? ":velo:R:3" : "");
  o << line;
  for (std::size_t i = 0; i < s.x.size(); ++i) {
    if (velocities)
      std::snprintf(line, sizeof line, "D %.17g %.17g 0 %.17g %.17g 0 1 %.17g\n", s.x[i], s.y[i],
                    s.vx[i], s.vy[i], s.omega[i]);
    else
      std::snprintf(line, sizeof line, "D %.17g %.17g 0 1 %.17g\n", s.x[i], s.y[i], s.omega[i]);
    o << line;
  }
}

fs::path scratch(const char* name) {
  const fs::path d = fs::temp_directory_path() /
                     ("roughgas_configuration_" + std::to_string(::getpid()) + "_" + name);
  fs::create_directories(d);
  return d;
}

TEST(InitialConfiguration, FirstStateEqualsTheFileBitForBit) {
  const fs::path d = scratch("roundtrip");
  const Scene base = parse_scene_string(kScene);
  engine::Simulation sim(base.model, 7, 0);
  sim.advance(3.0);
  engine::Snapshot before;
  sim.snapshot(before);
  write_xyz(d / "start.xyz", before, true);

  std::ofstream(d / "scene.toml") << kScene << "[initial]\nconfiguration = \"start.xyz\"\n";
  const Scene s = parse_scene_file((d / "scene.toml").string());
  ASSERT_TRUE(s.configuration);
  EXPECT_EQ(s.initial_configuration, (d / "start.xyz").lexically_normal().string());
  for (std::uint64_t replica : {0u, 1u}) {
    engine::Simulation started(s.model, s.run.seed, replica, nullptr, s.configuration.get());
    engine::Snapshot first;
    started.snapshot(first);
    EXPECT_EQ(first.time, 0.0);
    EXPECT_EQ(disks(first), disks(before)) << "replica " << replica;
  }
  fs::remove_all(d);
}

// Without velocities in the file they are drawn from each replica's stream: replicas differ.
TEST(InitialConfiguration, PositionsOnlyReplicasDrawTheirOwnVelocities) {
  const fs::path d = scratch("positions");
  const Scene base = parse_scene_string(kScene);
  engine::Simulation sim(base.model, 7, 0);
  engine::Snapshot before;
  sim.snapshot(before);
  write_xyz(d / "start.xyz", before, false);
  std::ofstream(d / "scene.toml") << kScene << "[initial]\nconfiguration = \"start.xyz\"\n";
  const Scene s = parse_scene_file((d / "scene.toml").string());
  ASSERT_TRUE(s.configuration);
  EXPECT_TRUE(s.configuration->vx.empty());
  engine::Snapshot a, b;
  engine::Simulation(s.model, s.run.seed, 0, nullptr, s.configuration.get()).snapshot(a);
  engine::Simulation(s.model, s.run.seed, 1, nullptr, s.configuration.get()).snapshot(b);
  EXPECT_NE(disks(a), disks(b));
  // The temperature asked for ([initial] present: T_tr = 1) is met exactly, as for a placed start.
  double sum = 0;
  for (std::size_t i = 0; i < a.vx.size(); ++i) sum += a.vx[i] * a.vx[i] + a.vy[i] * a.vy[i];
  EXPECT_NEAR(sum / (2.0 * static_cast<double>(a.vx.size())), 1.0, 1e-12);
  fs::remove_all(d);
}

// Positions given outside the box (one box length off) are wrapped onto the same disks.
TEST(InitialConfiguration, PositionsOutsideTheBoxAreWrappedIntoIt) {
  const fs::path d = scratch("wrap");
  const Scene base = parse_scene_string(kScene);
  engine::Snapshot before;
  engine::Simulation(base.model, 7, 0).snapshot(before);
  engine::Snapshot shifted = before;
  for (auto& x : shifted.x) x += shifted.box;
  for (auto& y : shifted.y) y -= shifted.box;
  write_xyz(d / "start.xyz", shifted, true);
  std::ofstream(d / "scene.toml") << kScene << "[initial]\nconfiguration = \"start.xyz\"\n";
  const Scene s = parse_scene_file((d / "scene.toml").string());
  ASSERT_TRUE(s.configuration);
  for (std::size_t i = 0; i < before.x.size(); ++i) {
    EXPECT_NEAR(s.configuration->x[i], before.x[i], 1e-12 * before.box);
    EXPECT_NEAR(s.configuration->y[i], before.y[i], 1e-12 * before.box);
    EXPECT_TRUE(s.configuration->x[i] >= 0 && s.configuration->x[i] < before.box);
  }
  fs::remove_all(d);
}

}  // namespace
}  // namespace roughgas
