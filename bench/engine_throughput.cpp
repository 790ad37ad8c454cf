// Engine throughput on one core: collisions per second, events per collision, memory.
// Plain main printing a table (each case is one long run; Google Benchmark's repetition
// machinery adds nothing here). Usage: engine_throughput [quick] | engine_throughput N [N ...]
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <numbers>
#include <string>

#include "engine/simulation.hpp"

using namespace roughgas::engine;

namespace {

double cpu_seconds() {
  timespec ts;
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return ts.tv_sec + 1e-9 * ts.tv_nsec;
}

// Rough driven scene of the paper: r = 0.1, r_t = 1, spin kicks at f_dr = 1 (the collision
// rate per particle is ~0.85 there) with T_dr from mean-field theory so that T_rot ~ 1.
Model rough_driven(int N) {
  Model m;
  m.N = N;
  m.area_fraction = 0.34;
  m.r = 0.1;
  m.r_t = 1.0;
  const double q = m.q, eta = q * 2 / (2 * (1 + q));
  const double A = (1 - m.r * m.r) / 4 + eta * (1 - eta) / 2, B = eta * eta / (2 * q),
               C = eta * (1 - eta / q) / (2 * q);
  const double nu = m.area_fraction, g = (1 - 7 * nu / 16) / ((1 - nu) * (1 - nu));
  const double G = 8 * nu * g / std::sqrt(std::numbers::pi);
  const double Gamma = 2 * std::sqrt(B / A) * (C - B * B / A);
  m.rotational = Driving{1.0, G * Gamma};  // H_dr = G Gamma  ->  T_rot = 1
  m.T_rot0 = 1.0;
  m.T_tr0 = B / A;
  return m;
}

// scenes/paper-fig2.toml itself: TC on, spin kicks at f_dr = 10 with T_dr = 10.
Model paper_fig2() {
  Model m;
  m.N = 11025;
  m.area_fraction = 0.34;
  m.r = 0.1;
  m.r_t = 1.0;
  m.tc = 1e-5;
  m.rotational = Driving{10.0, 10.0};
  return m;
}

Model smooth_elastic(int N) {
  Model m;
  m.N = N;
  m.area_fraction = 0.34;
  return m;
}

// One long run after a warm-up, timed in 5 equal chunks: the whole run's rate and the best
// chunk's (the machine is shared; the best chunk is the least disturbed).
void run_case(const char* name, const Model& m, double warm_per_particle, double min_coll) {
  Simulation s(m, 1, 0);
  s.advance(1e300, static_cast<std::uint64_t>(warm_per_particle * m.N));
  const auto c0 = s.counters();
  const auto e0 = s.stats();
  const auto total = static_cast<std::uint64_t>(std::max(min_coll, 5.0 * m.N));
  const double t0 = cpu_seconds();
  double best = 0;
  for (int chunk = 1; chunk <= 5; ++chunk) {
    const double tc = cpu_seconds();
    const auto before = s.counters().collisions;
    s.advance(1e300, c0.collisions + total * chunk / 5);
    best = std::max(best, (s.counters().collisions - before) / (cpu_seconds() - tc));
  }
  const double cpu = cpu_seconds() - t0;
  const auto c1 = s.counters();
  const auto e1 = s.stats();
  const double n = static_cast<double>(c1.collisions - c0.collisions);
  const double ev = static_cast<double>(e1.events - e0.events);
  // Memory once the sampling spans vx()/vy() have been asked for (they are filled on demand).
  (void)s.vx();
  (void)s.vy();
  const double sampled_bytes = static_cast<double>(s.stats().state_bytes) / m.N;
  std::printf("%-14s %8d %10.3f %10.3f %8.1f %8.1f %8.3f %8.3f %8.3f %8.3f %8.1f %8.1f\n", name,
              m.N, n / cpu / 1e6, best / 1e6, 1e9 * cpu / n, 1e9 * cpu / ev, ev / n,
              (c1.cell_crossings - c0.cell_crossings) / n, (e1.stale_events - e0.stale_events) / n,
              (e1.superseded_entries - e0.superseded_entries) / n,
              static_cast<double>(e1.state_bytes) / m.N, sampled_bytes);
  std::fflush(stdout);
}

}  // namespace

int main(int argc, char** argv) {
  const bool quick = argc > 1 && std::strcmp(argv[1], "quick") == 0;
  const bool only = argc > 1 && !quick;
  std::printf("%-14s %8s %10s %10s %8s %8s %8s %8s %8s %8s %8s %8s\n", "case", "N", "Mcoll/s",
              "Mcoll/s", "ns/coll", "ns/event", "events/", "cross/", "stale/", "skipped/", "bytes/",
              "bytes/");
  std::printf("%-14s %8s %10s %10s %8s %8s %8s %8s %8s %8s %8s %8s\n", "", "", "(cpu)",
              "(best 1/5)", "(cpu)", "(cpu)", "coll", "coll", "coll", "coll", "particle", "+spans");
  const double mc = quick ? 1e6 : 4e6;
  if (only) {  // just the given sizes, rough driven then smooth elastic
    for (int k = 1; k < argc; ++k) {
      const int N = std::atoi(argv[k]);
      if (N < 2) return 2;
      run_case("rough-driven", rough_driven(N), N >= 100000 ? 3 : 20, mc);
      run_case("smooth-elastic", smooth_elastic(N), N >= 100000 ? 3 : 20, mc);
    }
    return 0;
  }
  run_case("rough-driven", rough_driven(11025), 20, 2 * mc);
  run_case("paper-fig2", paper_fig2(), 50, 2 * mc);
  run_case("smooth-elastic", smooth_elastic(11025), 20, 2 * mc);
  for (int N : {1000, 10000, 100000, 1000000}) {
    if (quick && N > 100000) break;
    run_case("smooth-elastic", smooth_elastic(N), N >= 100000 ? 3 : 20, mc);
    run_case("rough-driven", rough_driven(N), N >= 100000 ? 3 : 20, mc);
  }
  return 0;
}
