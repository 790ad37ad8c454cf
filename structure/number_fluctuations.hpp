#pragma once
// Number fluctuations: the box cut into m x m square sub-boxes of side l = L / m, the disks
// counted by centre, var(n) / <n> over the sub-boxes of each snapshot, for every m in kDivisions
// with l >= kMinSide. Equilibrium disks: var/<n> -> S(0) (1 - l^2 / L^2) for l >> 2a (the
// canonical box: a sub-box's surplus is the rest's deficit), S(0) = henderson_S0(nu).
#include <vector>

#include "engine/simulation.hpp"
#include "structure/binned.hpp"

namespace roughgas::structure {

class NumberFluctuations {
 public:
  static constexpr double kMinSide = 4.0;  // two diameters

  explicit NumberFluctuations(double L = 0);
  void add(const engine::Snapshot& s);

  const std::vector<int>& divisions() const { return m_; }  // m of each point; l = L / m
  const BinnedSeries& curve() const { return ratio_; }
  std::vector<int>& divisions() { return m_; }
  BinnedSeries& curve() { return ratio_; }

 private:
  std::vector<int> m_;
  BinnedSeries ratio_;
};

}  // namespace roughgas::structure
