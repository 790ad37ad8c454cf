// Long-run bookkeeping check: one replica of N = 1000 driven rough disks for 1e9
// collisions. The energy books must balance to 1e-9 relative all along:
//     E(t) - E(0) = injected(t) - dissipated(t)
// (E from the velocities and spins, the two sums kept by the engine), and the clock must
// keep full precision across its re-basings: the time of the k-th kick is k / f_dr.
// Prints progress, the worst relative error, the time and the throughput; exit 1 if a check
// fails. Usage: long_run [COLLISIONS=1e9] [N=1000]. Opt-in CTest: long_run_energy_bookkeeping
// (label "long"; ctest -L long), not part of the default suite (it takes ~5-10 minutes).
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <string>

#include "engine/simulation.hpp"

using namespace roughgas::engine;

namespace {

double wall_seconds() {
  timespec ts;
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

}  // namespace

int main(int argc, char** argv) {
  const double total = argc > 1 ? std::atof(argv[1]) : 1e9;
  const int N = argc > 2 ? std::atoi(argv[2]) : 1000;
  if (!(total >= 1) || N < 2) {
    std::fprintf(stderr, "usage: long_run [COLLISIONS=1e9] [N=1000]\n");
    return 2;
  }
  Model m;
  m.N = N;
  m.area_fraction = 0.34;
  m.r = 0.5;
  m.r_t = 1.0;
  m.rotational = Driving{10.0, 1.0};  // H_dr = 10: T_tr ~ 4.3, T_rot ~ 12.2 (mean field)
  m.T_tr0 = 4.3;
  m.T_rot0 = 12.2;
  Simulation s(m, 1, 0);

  const double E0 = s.kinetic_energy();
  const auto limit = static_cast<std::uint64_t>(total);
  const std::uint64_t chunk = std::max<std::uint64_t>(limit / 50, 1);
  double worst_E = 0, worst_inj = 0, worst_clock = 0;
  const double w0 = wall_seconds();
  std::printf("long_run: N = %d, %.3g collisions, r = %g, r_t = %g, f_dr = %g, T_dr = %g\n", N,
              total, m.r, m.r_t, m.rotational->f_dr, m.rotational->T_dr);
  std::printf("%14s %14s %12s %12s %12s %10s\n", "collisions", "time", "E", "rel_err(E)",
              "rel_err(inj)", "wall_s");
  while (s.counters().collisions < limit) {
    const auto target = std::min(limit, s.counters().collisions + chunk);
    const auto st = s.advance(1e300, target);
    if (st == AdvanceStatus::collapse) {
      std::printf("collapse guard fired at t = %.17g\n", s.time());
      return 1;
    }
    const auto& c = s.counters();
    const double E = s.kinetic_energy();
    const double books = E0 + c.injected - c.dissipated;
    const double diff = std::abs(E - books);
    const double rel_E = diff / E;                    // against the energy in the gas
    const double rel_inj = diff / (E0 + c.injected);  // against the energy passed through
    // The clock: between the k-th and (k+1)-th kick.
    const double f = m.rotational->f_dr, k = static_cast<double>(c.kicks);
    const double t = s.time();
    const double clock =
        t < k / f ? (k / f - t) * f : (t >= (k + 1) / f ? (t - (k + 1) / f) * f : 0);
    worst_E = std::max(worst_E, rel_E);
    worst_inj = std::max(worst_inj, rel_inj);
    worst_clock = std::max(worst_clock, clock);
    std::printf("%14llu %14.6f %12.6g %12.3e %12.3e %10.1f\n",
                static_cast<unsigned long long>(c.collisions), t, E, rel_E, rel_inj,
                wall_seconds() - w0);
    std::fflush(stdout);
  }
  const double wall = wall_seconds() - w0;
  const auto es = s.stats();
  const double gap = s.min_gap();
  std::printf(
      "\nresult: %llu collisions in %.1f s (%.3g collisions/s), simulated time %.6f, "
      "%llu kicks, %llu clock re-basings\n",
      static_cast<unsigned long long>(s.counters().collisions), wall,
      static_cast<double>(s.counters().collisions) / wall, s.time(),
      static_cast<unsigned long long>(s.counters().kicks),
      static_cast<unsigned long long>(es.rebases));
  std::printf(
      "worst relative energy error: %.3e of E, %.3e of E(0) + injected "
      "(injected %.6g, dissipated %.6g)\n",
      worst_E, worst_inj, s.counters().injected, s.counters().dissipated);
  std::printf("kick clock off by %.3g kick periods; min gap %.3g\n", worst_clock, gap);
  const bool ok = worst_E <= 1e-9 && worst_clock == 0 && gap > -1e-9;
  std::printf("%s\n", ok ? "PASS" : "FAIL");
  return ok ? 0 : 1;
}
