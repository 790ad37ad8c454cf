// Throughput of the ensemble on the paper's scene (N = 11025, nu = 0.34, r = 0.1, r_t = 1,
// rotational driving): the bare engine, one replica with all statistics, and the ensemble on
// 1 and 2 threads. Prints collisions per second and the ratios the issue asks for:
//   statistics overhead = 1 - (replica with statistics) / (bare engine)   (target <= 5 %)
//   thread scaling      = (2 threads) / (1 thread)                        (target >= 1.9)
// Usage: bench/ensemble_throughput [N] [collisions per particle sampled]
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <limits>

#include "ensemble/ensemble.hpp"
#include "theory/mean_field.hpp"

using namespace roughgas;

namespace {

Scene paper_scene(int N, double sample) {
  Scene s;
  s.model.N = N;
  s.model.area_fraction = 0.34;
  s.model.r = 0.1;
  s.model.r_t = 1.0;
  s.model.rotational = engine::Driving{6.0, 1.0};  // f_dr ~ collision rate at T_tr ~ 1
  const auto p = theory::predict({.nu = 0.34, .q = 0.4, .r = 0.1, .r_t = 1.0, .H_dr = 6.0});
  s.model.T_tr0 = p.steady.T_tr;
  s.model.T_rot0 = p.steady.T_rot;
  s.run.replicas = 2;
  s.run.equilibrate = 20;
  s.run.sample = sample;
  s.run.samples = 100;
  s.observe.snapshot = false;
  return s;
}

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

}  // namespace

int main(int argc, char** argv) {
  const int N = argc > 1 ? std::atoi(argv[1]) : 11025;
  const double sample = argc > 2 ? std::atof(argv[2]) : 200.0;
  const Scene scene = paper_scene(N, sample);

  // Bare engine: the same number of collisions, no sampling at all.
  const auto total = static_cast<std::uint64_t>((scene.run.equilibrate + sample) * N / 2);
  engine::Simulation sim(scene.model, scene.run.seed, 0);
  auto t0 = std::chrono::steady_clock::now();
  sim.advance(std::numeric_limits<double>::infinity(), total);
  const double bare = sim.counters().collisions / seconds_since(t0);

  // One replica with every statistic the scene asks for.
  ReplicaRun run(scene, 0);
  t0 = std::chrono::steady_clock::now();
  run.run(nullptr, nullptr);
  const double with_stats = run.result().collisions_total / seconds_since(t0);

  double ens[2] = {0, 0};
  for (int threads : {1, 2}) {
    EnsembleOptions o;
    o.first = 0;
    o.last = 2;
    o.threads = threads;
    const auto r = run_ensemble(scene, o);
    std::uint64_t c = 0;
    for (const auto& x : r.results) c += x.collisions_total;
    ens[threads - 1] = c / r.wall_s;
  }
  std::printf("N = %d, %.0f collisions per particle per replica\n", N,
              scene.run.equilibrate + sample);
  std::printf("bare engine            %8.3f M collisions/s\n", bare / 1e6);
  std::printf("replica + statistics   %8.3f M collisions/s  (overhead %.1f %%)\n", with_stats / 1e6,
              100.0 * (1.0 - with_stats / bare));
  std::printf("ensemble, 1 thread     %8.3f M collisions/s\n", ens[0] / 1e6);
  std::printf("ensemble, 2 threads    %8.3f M collisions/s  (ratio %.2f)\n", ens[1] / 1e6,
              ens[1] / ens[0]);
  return 0;
}
