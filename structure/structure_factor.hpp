#pragma once
// The static structure factor S(k) = |sum_j exp(i k.r_j)|^2 / N on the lattice of the periodic
// box, k = (2 pi / L)(m_x, m_y), summed directly over every k with |m| <= kMMax (one of each
// pair +-k), averaged over the directions of each shell |m|^2. S_k_min is the shell |m| = 1,
// k = 2 pi / L, averaged over its two directions.
#include <cstddef>
#include <vector>

#include "engine/simulation.hpp"
#include "structure/binned.hpp"

namespace roughgas::structure {

class StructureFactor {
 public:
  static constexpr int kMMax = 16;

  StructureFactor();
  void add(const engine::Snapshot& s);

  // Shell k: |m|^2 = shell_m2()[k]; |k| = 2 pi sqrt(m2) / L.
  const std::vector<int>& shell_m2() const { return m2_; }
  const BinnedSeries& curve() const { return S_; }
  const std::vector<double>& kmin_series() const { return kmin_; }
  BinnedSeries& curve() { return S_; }
  std::vector<double>& kmin_series() { return kmin_; }

 private:
  std::vector<int> m2_;                  // distinct |m|^2, ascending
  std::vector<int> mx_, my_, shell_of_;  // the half-plane wave vectors and their shell
  BinnedSeries S_;
  std::vector<double> kmin_;
};

}  // namespace roughgas::structure
