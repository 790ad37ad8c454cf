#pragma once
// Ensemble estimates of means over the sampled span: the replica is the independent unit, and
// within a replica samples are correlated in time, so the error is the larger of the
// replica-spread standard error and the within-replica blocking error.
#include <cstddef>
#include <functional>
#include <string>
#include <vector>

#include "analysis/summary.hpp"
#include "ensemble/replica.hpp"

namespace roughgas::analysis {

// Replicas are the independent units: below ~10 of them the error itself is uncertain by more
// than 24 %, so one significant digit is quoted then.
int error_digits(std::size_t replicas);

// An Observable with PDG text; a non-finite error is left out.
Observable make_observable(double value, double error, std::size_t replicas, std::string method);

// value(statistical)(systematic) with both brackets in the digits of the statistical error,
// e.g. "1.535(2)(92)"; empty when the error is not a usable number.
std::string text_with_systematic(double value, double error, double systematic, int max_digits);

// A per-sample series of one replica.
using SeriesFn = std::function<std::vector<double>(const ReplicaResult&)>;

struct Estimate {
  double value = 0, error = 0, se_between = 0, se_within = 0;
  std::size_t replicas = 0;
  std::vector<double> per_replica;
  std::string method;
};

// Mean of the replica means of `series`; error as above, with the method spelled out.
Estimate estimate(const std::vector<const ReplicaResult*>& ok, const SeriesFn& series);

// Mean over replicas of one number per replica; error from their spread (absent for one).
Observable replica_mean(const std::vector<double>& per_replica, std::string method);

}  // namespace roughgas::analysis
