// The one-program A/B benchmark of the engine: the current engine (roughgas::engine) and the
// engine of another git revision (roughgas_old::engine, extracted and renamed by
// bench/engine_ab.sh, which builds this file; it is not part of the CMake build) advance the
// same scene from the same seed in alternating chunks of collisions, so both see the same
// machine at nearly the same moments. Same trajectories, so the same work per chunk: the
// paired ratio new/old of each chunk's CPU time is the measurement.
//
// Usage: engine_ab SCENE N [pairs] [collisions per chunk] [warm-up collisions per particle]
//   SCENE: rough (r = 0.1, r_t = 1, nu = 0.34, spin kicks f_dr = 10, T_dr = 10)
//          tc    (the same with TC, tc = 1e-5: scenes/paper-fig2.toml)
//          smooth (elastic smooth disks, nu = 0.34)
#include <algorithm>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <string>
#include <vector>

#include "engine/simulation.hpp"
#include "engine_old/simulation.hpp"

namespace {

namespace now_ = roughgas::engine;
namespace old_ = roughgas_old::engine;

double cpu_seconds() {
  timespec ts;
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return ts.tv_sec + 1e-9 * ts.tv_nsec;
}

template <class Model, class Driving>
Model scene(const std::string& name, int N) {
  Model m;
  m.N = N;
  m.area_fraction = 0.34;
  if (name == "smooth") return m;
  m.r = 0.1;
  m.r_t = 1.0;
  m.rotational = Driving{10.0, 10.0};
  if (name == "tc") m.tc = 1e-5;
  return m;
}

// Both engines must be on the same trajectory, or the comparison is of different work.
bool same_state(const now_::Simulation& a, const old_::Simulation& b) {
  now_::Snapshot sa;
  old_::Snapshot sb;
  a.snapshot(sa);
  b.snapshot(sb);
  auto same = [](const std::vector<double>& x, const std::vector<double>& y) {
    return x.size() == y.size() &&
           (x.empty() || std::memcmp(x.data(), y.data(), x.size() * sizeof(double)) == 0);
  };
  return sa.time == sb.time && same(sa.x, sb.x) && same(sa.y, sb.y) && same(sa.vx, sb.vx) &&
         same(sa.vy, sb.vy) && same(sa.omega, sb.omega) &&
         a.counters().collisions == b.counters().collisions &&
         a.counters().cell_crossings == b.counters().cell_crossings;
}

template <class Sim>
double chunk(Sim& s, std::uint64_t n) {
  const double t0 = cpu_seconds();
  s.advance(1e300, s.counters().collisions + n);
  return cpu_seconds() - t0;
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const std::size_t m = v.size() / 2;
  return v.size() % 2 ? v[m] : 0.5 * (v[m - 1] + v[m]);
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 3) {
    std::fprintf(stderr, "usage: %s rough|tc|smooth N [pairs] [collisions/chunk] [warm-up/N]\n",
                 argv[0]);
    return 2;
  }
  const std::string name = argv[1];
  const int N = std::atoi(argv[2]);
  const int pairs = argc > 3 ? std::atoi(argv[3]) : 10;
  const auto per_chunk = static_cast<std::uint64_t>(argc > 4 ? std::atof(argv[4]) : 1e6);
  const double warm = argc > 5 ? std::atof(argv[5]) : (N >= 100000 ? 2.0 : 20.0);
  if (name != "rough" && name != "tc" && name != "smooth") return 2;
  if (N < 2 || pairs < 1 || per_chunk < 1) return 2;

  now_::Simulation a(scene<now_::Model, now_::Driving>(name, N), 1, 0);
  old_::Simulation b(scene<old_::Model, old_::Driving>(name, N), 1, 0);
  const auto w = static_cast<std::uint64_t>(warm * N);
  const double wa = chunk(a, w), wb = chunk(b, w);
  std::printf(
      "scene %s  N %d  %d pairs of %llu collisions  warm-up %llu collisions "
      "(new %.2f s, old %.2f s)\n",
      name.c_str(), N, pairs, static_cast<unsigned long long>(per_chunk),
      static_cast<unsigned long long>(w), wa, wb);
  if (!same_state(a, b)) {
    std::printf("DIFFERENT TRAJECTORIES after the warm-up: the comparison is void\n");
    return 1;
  }
  std::printf("%5s %12s %12s %10s\n", "pair", "old ns/coll", "new ns/coll", "new/old");
  std::vector<double> t_old, t_new, ratio;
  for (int k = 0; k < pairs; ++k) {
    double to, tn;
    if (k % 2 == 0) {  // alternate who goes first
      to = chunk(b, per_chunk);
      tn = chunk(a, per_chunk);
    } else {
      tn = chunk(a, per_chunk);
      to = chunk(b, per_chunk);
    }
    t_old.push_back(1e9 * to / per_chunk);
    t_new.push_back(1e9 * tn / per_chunk);
    ratio.push_back(tn / to);
    std::printf("%5d %12.1f %12.1f %10.4f\n", k + 1, t_old.back(), t_new.back(), ratio.back());
    std::fflush(stdout);
  }
  const bool same = same_state(a, b);
  const double best_old = *std::min_element(t_old.begin(), t_old.end());
  const double best_new = *std::min_element(t_new.begin(), t_new.end());
  std::printf("best chunk: old %.1f ns/coll, new %.1f ns/coll, new/old %.4f\n", best_old, best_new,
              best_new / best_old);
  std::printf("median paired new/old %.4f (min %.4f, max %.4f); trajectories %s\n", median(ratio),
              *std::min_element(ratio.begin(), ratio.end()),
              *std::max_element(ratio.begin(), ratio.end()), same ? "bit-identical" : "DIFFERENT");
  return same ? 0 : 1;
}
