#pragma once
// The small spin-driven scene the replica, scheduler, kick-cycle and structure-hook tests start
// from (one replica, r = 0.5, rough).
#include <cstdint>
#include <string>

#include "scene/scene.hpp"

namespace roughgas::test {

inline Scene driven_scene(int N, double f_dr, double sample, int samples, std::uint64_t seed,
                          std::string name) {
  Scene s;
  s.name = std::move(name);
  s.model.N = N;
  s.model.area_fraction = 0.3;
  s.model.r = 0.5;
  s.model.r_t = 1.0;
  s.model.rotational = engine::Driving{f_dr, 1.0};
  s.run.replicas = 1;
  s.run.seed = seed;
  s.run.equilibrate = 5;
  s.run.sample = sample;
  s.run.samples = samples;
  s.observe.bins = 20;
  return s;
}

}  // namespace roughgas::test
