#pragma once
// Contact clusters: disks whose gap |r_ij| - 2a is below kGap are joined (union-find over the
// pairs the O(N) neighbour search finds); per snapshot the size distribution (clusters of each
// size), the particle-weighted mean size sum s^2 / N and the largest cluster's share of N.
#include <cstdint>
#include <vector>

#include "engine/simulation.hpp"

namespace roughgas::structure {

class ContactClusters {
 public:
  static constexpr double kGap = 0.1;         // a tenth of a radius
  static constexpr std::size_t kSizes = 512;  // counts kept per size 1..kSizes; larger pooled

  ContactClusters() : counts_(kSizes + 1, 0) {}
  void add(const engine::Snapshot& s);

  // counts()[s - 1]: clusters of size s summed over snapshots (s <= kSizes); the last entry
  // pools every larger cluster.
  const std::vector<std::uint64_t>& counts() const { return counts_; }
  const std::vector<double>& mean_size_series() const { return mean_size_; }
  const std::vector<double>& largest_series() const { return largest_; }
  std::vector<std::uint64_t>& counts() { return counts_; }
  std::vector<double>& mean_size_series() { return mean_size_; }
  std::vector<double>& largest_series() { return largest_; }

 private:
  std::vector<std::uint64_t> counts_;
  std::vector<double> mean_size_, largest_;
};

}  // namespace roughgas::structure
