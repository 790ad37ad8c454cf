#include "app/run_time.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <utility>
#include <vector>

#include "analysis/summarize.hpp"

namespace roughgas::app {
namespace {

// "3.2e+05 s (3.7 days)".
std::string duration_text(double s) {
  char buf[64];
  if (s >= 86400 * 365.0)
    std::snprintf(buf, sizeof buf, "%.2g s (%.1f years)", s, s / (86400 * 365.0));
  else
    std::snprintf(buf, sizeof buf, "%.2g s (%.1f days)", s, s / 86400);
  return buf;
}

std::string num(double x) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.3g", x);
  return buf;
}

}  // namespace

WorkEstimate estimate_work(const Scene& scene, int replicas) {
  const auto& m = scene.model;
  const double n = m.N, per_particle = scene.run.equilibrate + scene.run.sample;
  WorkEstimate w;
  w.collisions = per_particle * n / 2 * replicas;
  // Each collision ends two free flights of mean length lambda = 1 / (2 sqrt2 n_d sigma)
  // (2D, sigma = 2a = 2, n_d = nu / pi), and a flight crosses 4 lambda / (pi w) cells of side
  // w ~ 2.4 (engine/cell_grid.hpp): about 0.59 / nu crossings per collision.
  // 3D: lambda = 1 / (sqrt2 n_d pi sigma^2) = 1 / (3 sqrt2 phi) with n_d = 3 phi / (4 pi), and a
  // flight crosses 3 lambda / (2 w) cells of side w ~ 2 (engine/cell_grid3.hpp).
  if (m.dimension == 3) {
    const double lambda = 1.0 / (3 * std::numbers::sqrt2 * m.volume_fraction);
    w.crossings = w.collisions * 2 * 3 * lambda / (2 * 2.0);
  } else {
    const double lambda = std::numbers::pi / (4 * std::numbers::sqrt2 * m.area_fraction);
    w.crossings = w.collisions * 2 * 4 * lambda / (std::numbers::pi * 2.4);
  }
  // Measured at N = 256 (one thread): 0.04 M collisions/s at nu = 1e-2, 4000/s at 1e-3, 320/s
  // at 1e-4, i.e. a crossing costs about what a collision does.
  w.crossing_work = w.crossings;
  // Kicks: f_dr per unit time over the span the collisions take at the steady collision rate.
  double f = 0;
  for (const auto* d : {&m.rotational, &m.translational})
    if (d->has_value()) f += (*d)->f_dr;
  if (f > 0) {
    try {
      const auto th = analysis::theory_for(scene);
      const double rate = th.prediction.steady.collision_rate;  // per particle
      if (th.prediction.steady.exists && rate > 0 && std::isfinite(rate)) {
        w.kicks = f * (per_particle / rate) * replicas;
        // A spin kick draws one Gaussian per disk (~0.1 of a collision's work); a velocity
        // kick also re-predicts every disk (~1).
        w.kick_work = w.kicks * n * (m.translational ? 1.0 : 0.1);
      }
    } catch (const std::exception&) {
      // No theory for this scene: the kicks are left out of the estimate.
    }
  }
  return w;
}

std::optional<std::string> long_run_warning(const Scene& scene, int replicas, int threads) {
  if (replicas <= 0) return std::nullopt;
  const WorkEstimate w = estimate_work(scene, replicas);
  const double lanes = std::max(1, std::min(threads, replicas));
  const double seconds = w.events() / (kEventsPerThreadSecond * lanes);
  if (!(seconds > kLongRunSeconds)) return std::nullopt;
  // Every term of at least a tenth of the work, largest first, each with its key.
  std::vector<std::pair<double, std::string>> terms;
  terms.emplace_back(
      w.collisions,
      "run.equilibrate + run.sample = " + num(scene.run.equilibrate + scene.run.sample) +
          " collisions per disk x system.N = " + std::to_string(scene.model.N) +
          " x run.replicas = " + std::to_string(replicas) + " is ~" + num(w.collisions) +
          " collisions");
  const bool spheres = scene.model.dimension == 3;
  terms.emplace_back(
      w.crossing_work,
      std::string(spheres ? "system.volume_fraction = " : "system.area_fraction = ") +
          num(spheres ? scene.model.volume_fraction : scene.model.area_fraction) + " makes ~" +
          num(w.crossings / w.collisions) + " cell crossings per collision");
  if (w.kicks > 0) {
    const bool rot = scene.model.rotational.has_value();
    const auto& d = rot ? scene.model.rotational : scene.model.translational;
    terms.emplace_back(w.kick_work,
                       std::string(rot ? "driving.rotational.f_dr" : "driving.translational.f_dr") +
                           " = " + num(d->f_dr) + " makes ~" + num(w.kicks) +
                           " kicks of all N disks");
  }
  std::sort(terms.begin(), terms.end(),
            [](const auto& a, const auto& b) { return a.first > b.first; });
  std::string why;
  for (const auto& [work, text] : terms)
    if (work >= 0.1 * w.events()) why += (why.empty() ? "" : "; ") + text;
  return "this run is estimated to take about " + duration_text(seconds) + " on " +
         std::to_string(static_cast<int>(lanes)) + (lanes == 1 ? " thread" : " threads") + " at ~" +
         num(kEventsPerThreadSecond / 1e6) + " M events/s each: " + why +
         "; Ctrl-C or SIGTERM stops it";
}

}  // namespace roughgas::app
