#pragma once
// A run that would take days is said before it starts: one warning line with the estimated
// time and the key that makes it long. It still runs (and stops on a signal as always).
#include <optional>
#include <string>

#include "scene/scene.hpp"

namespace roughgas::app {

// The engine's work of `replicas` replicas of `scene` in collision-equivalent events:
// collisions, cell crossings (a free path spans many cells at low area fraction) and kicks
// (each touches every disk).
struct WorkEstimate {
  double collisions = 0, crossings = 0, kicks = 0;  // counts
  double crossing_work = 0, kick_work = 0;          // their cost in events
  double events() const { return collisions + crossing_work + kick_work; }
};
WorkEstimate estimate_work(const Scene& scene, int replicas);

// Collision-equivalent events per second of one thread on this kind of machine (docs/
// performance.md measures 1.9-2.9 M collisions/s, each with ~1.7 cell crossings at nu = 0.34,
// so the estimate errs long by up to 2x in ordinary runs).
inline constexpr double kEventsPerThreadSecond = 3e6;
// Runs estimated longer than this are warned about.
inline constexpr double kLongRunSeconds = 86400;

// The warning (without "roughgas: warning: ") when `replicas` replicas on `threads` threads
// are estimated to take longer than kLongRunSeconds; empty otherwise.
std::optional<std::string> long_run_warning(const Scene& scene, int replicas, int threads);

}  // namespace roughgas::app
