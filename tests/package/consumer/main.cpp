// Builds and runs the engine from the installed package: an elastic smooth gas conserves its
// kinetic energy, and the mean-field theory of a parsed scene exists.
#include <cmath>
#include <cstdio>

#include <roughgas/analysis/summarize.hpp>
#include <roughgas/engine/simulation.hpp>
#include <roughgas/scene/parser.hpp>

int main() {
  roughgas::engine::Model m;
  m.N = 400;
  m.area_fraction = 0.3;
  m.r = 1.0;
  m.r_t = -1.0;
  roughgas::engine::Simulation sim(m, 7, 0);
  const double e0 = sim.kinetic_energy();
  sim.advance(5.0);
  const double e1 = sim.kinetic_energy();
  const auto scene = roughgas::parse_scene_string(
      "[system]\nN = 64\narea_fraction = 0.34\n[collision]\nr = 0.1\nr_t = 1.0\n"
      "[driving.rotational]\nf_dr = 10.0\nT_dr = 10.0\n");
  const auto theory = roughgas::analysis::theory_for(scene);
  std::printf("collisions %llu, energy %.12g -> %.12g, mean-field R %.4f\n",
              static_cast<unsigned long long>(sim.counters().collisions), e0, e1,
              theory.prediction.steady.R);
  const bool ok = sim.counters().collisions > 1000 && std::abs(e1 - e0) < 1e-9 * e0 &&
                  std::abs(theory.prediction.steady.R - 3.4255) < 1e-3;
  return ok ? 0 : 1;
}
