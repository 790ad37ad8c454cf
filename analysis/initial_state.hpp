#pragma once
// Where a replica starts when the scene has no [initial]: where it should end up, so little of
// the run is transient.
#include "scene/scene.hpp"

namespace roughgas::analysis {

// Without [initial]: the mean-field steady state (T_tr, T_rot) when driven, the homogeneous
// cooling ratio R (T_tr = 1, T_rot = R) when cooling, else T_tr = T_rot = 1. With [initial]
// (scene.initial_given) the scene is left as it is.
void resolve_initial_state(Scene& scene);

}  // namespace roughgas::analysis
