#include "analysis/initial_state.hpp"

#include "analysis/summarize.hpp"

namespace roughgas::analysis {

void resolve_initial_state(Scene& scene) {
  if (scene.initial_given) return;
  auto& m = scene.model;
  m.T_tr0 = 1.0;
  m.T_rot0 = 1.0;
  const auto p = theory_for(scene).prediction;
  if ((m.rotational || m.translational) && p.steady.exists) {
    m.T_tr0 = p.steady.T_tr;
    if (p.steady.T_rot > 0) m.T_rot0 = p.steady.T_rot;  // 0: rotation decoupled (r_t = -1)
  } else if (!m.rotational && !m.translational && p.cooling.exists && p.cooling.R) {
    m.T_rot0 = *p.cooling.R;
  }
}

}  // namespace roughgas::analysis
