#pragma once
// Growing an ensemble toward target errors (run.target): how far each target is, and how many
// replicas meet it if the standard error falls as replicas^-1/2 (independent replicas).
#include <vector>

#include "analysis/summary.hpp"
#include "scene/scene.hpp"

namespace roughgas::analysis {

// The replicas that bring `error` (measured at n replicas) down to `wanted`, as a real number:
// n (error/wanted)^2. Not a usable error or wanted <= 0: 2n (double and look again).
double replicas_for_error(int n, double error, double wanted);

// The same law for cost: cost ∝ replicas, so the cost for `wanted` from `error` at `cost`.
double cost_for_error(double cost, double error, double wanted);

struct TargetCheck {
  std::vector<TargetOutcome::Item> items;  // one per target, in order
  bool all_met = true;                     // every target of an observable the summary has is met
  double need = 0;                         // replicas that meet them all (>= n)
};

// Each target against summary (n replicas). An observable the scene does not measure (T_rot of
// smooth disks) is listed, not met, and holds nothing up.
TargetCheck check_targets(const std::vector<Target>& targets, const Summary& summary, int n);

// The next batch's total replicas: 10 % beyond need, at most 4n, whole rounds of `threads`,
// within (n, cap].
int next_batch(double need, int n, int threads, int cap);

}  // namespace roughgas::analysis
