#pragma once
// Free cooling: does the gas stay in the homogeneous cooling state (HCS)? In the HCS the ratio
// R = T_rot/T_tr is constant and T_tr^(-1/2) grows linearly in time (Haff's law,
// T_tr = T_tr0/(1 + t/tau)^2). A gas that clusters or forms vortices leaves it: R drifts and
// the cooling slows (the Haff slope d T_tr^(-1/2)/dt falls). The sampled span is cut in four
// quarters; each replica gives R and the Haff slope per quarter, and the change from the first
// quarter is tested over replicas (paired, Student t with R - 1 degrees of freedom at the
// two-sided tail of 3 Gaussian sigma, as the steady-state tests). The first quarter that
// differs is when the gas left the HCS.
#include <vector>

#include "analysis/summary.hpp"
#include "ensemble/replica.hpp"

namespace roughgas::analysis {

// Empty for driven and elastic scenes.
std::optional<Homogeneity> homogeneity_of(const Scene& scene, const Theory& theory,
                                          const std::vector<const ReplicaResult*>& ok);

}  // namespace roughgas::analysis
