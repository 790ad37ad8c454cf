#pragma once
// Pre-collision normal relative velocities u_n: the engine's CollisionLog (a histogram of bins
// of width sqrt(T_ref) / kPerSigma out to kBins of them, plus sums), and per sampling interval
// the mean of u_n and of u_n^2 over the collisions in it, the units of the error.
#include <cstdint>
#include <vector>

#include "engine/simulation.hpp"

namespace roughgas::structure {

class CollisionStatistics {
 public:
  static constexpr int kBins = 240, kPerSigma = 20;

  explicit CollisionStatistics(double T_ref = 1.0);
  engine::CollisionLog& log() { return log_; }
  const engine::CollisionLog& log() const { return log_; }
  // At a sampling instant: closes the interval since the last mark (the first mark opens one).
  void mark();

  engine::CollisionLog log_;
  bool open_ = false;
  std::uint64_t n0_ = 0;
  double sum0_ = 0, sum20_ = 0;
  std::vector<double> un_mean_, un2_mean_, count_;  // per interval
};

}  // namespace roughgas::structure
