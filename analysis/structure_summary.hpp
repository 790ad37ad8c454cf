#pragma once
// The structure and dynamics observables of an ensemble (structure/observables.hpp per
// replica) as Summary observables and curves with errors over replicas.
#include <vector>

#include "analysis/summary.hpp"
#include "ensemble/replica.hpp"

namespace roughgas::analysis {

// Adds what the replicas measured (nothing when the scene asked for none of it): observables
// g_contact, S_k_min, cluster_*, C_*_contact, vacf_*, spin_decorrelation_time, un_*,
// collision_excess*, and s.structure's curves. Needs T_tr and collision_rate in s already.
void add_structure(const Scene& scene, const std::vector<const ReplicaResult*>& ok, Summary& s);

}  // namespace roughgas::analysis
