// Preparation cost: building a replica (placement, velocities, spins, cells, renumbering,
// first predictions, calendar) and its first collision, on one core, at large N.
// Usage: prepare [N ...]   (default 1e5 1e6 1e7). Prints CPU and wall seconds per phase.
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <vector>

#include "engine/simulation.hpp"

using namespace roughgas::engine;

namespace {

double cpu_seconds() {
  timespec ts;
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}
double wall_seconds() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

// The rough driven scene of engine_throughput (r = 0.1, r_t = 1, spin kicks), nu = 0.34.
Model rough_driven(int N) {
  Model m;
  m.N = N;
  m.area_fraction = 0.34;
  m.r = 0.1;
  m.r_t = 1.0;
  m.rotational = Driving{1.0, 1.0};
  m.T_rot0 = 1.0;
  return m;
}

}  // namespace

int main(int argc, char** argv) {
  std::vector<int> ns;
  for (int a = 1; a < argc; ++a) ns.push_back(static_cast<int>(std::atof(argv[a])));
  if (ns.empty()) ns = {100000, 1000000, 10000000};
  std::printf("%10s %12s %12s %14s %12s\n", "N", "prepare cpu", "prepare wall", "1st coll cpu",
              "B/particle");
  for (int N : ns) {
    const Model m = rough_driven(N);
    const double c0 = cpu_seconds(), w0 = wall_seconds();
    Simulation s(m, 1, 0);
    const double c1 = cpu_seconds(), w1 = wall_seconds();
    s.advance(1e300, 1);  // the first collision (the calendar tunes itself at the first pop)
    const double c2 = cpu_seconds();
    std::printf("%10d %11.3fs %11.3fs %13.3fs %12.1f\n", N, c1 - c0, w1 - w0, c2 - c1,
                static_cast<double>(s.stats().state_bytes) / N);
    std::fflush(stdout);
  }
  return 0;
}
