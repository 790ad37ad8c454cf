#pragma once
// Equal-time spatial correlations of distinct disks against their distance r, in bins of kDr
// from contact to kRMax: longitudinal <(v_i.rh)(v_j.rh)>, transverse <(v_i.th)(v_j.th)> (rh the
// unit vector between them, th perpendicular) over <v_x^2>, and spin <w_i w_j> over <w^2>, each
// snapshot's mean velocity and mean spin taken out. Zero in equilibrium, but for the fixed
// total momentum: -1/(N - 1).
#include <vector>

#include "engine/simulation.hpp"
#include "structure/binned.hpp"

namespace roughgas::structure {

class VelocityCorrelations {
 public:
  static constexpr double kRMax = 20.0, kDr = 0.25;

  VelocityCorrelations() : L_(bins()), T_(bins()), W_(bins()) {}
  static std::size_t bins() { return static_cast<std::size_t>((kRMax - 2.0) / kDr + 0.5); }
  static double r_of(std::size_t k) { return 2.0 + (static_cast<double>(k) + 0.5) * kDr; }

  void add(const engine::Snapshot& s);

  const BinnedSeries& longitudinal() const { return L_; }
  const BinnedSeries& transverse() const { return T_; }
  const BinnedSeries& spin() const { return W_; }  // empty snapshots: no rotation
  BinnedSeries& longitudinal() { return L_; }
  BinnedSeries& transverse() { return T_; }
  BinnedSeries& spin() { return W_; }

 private:
  BinnedSeries L_, T_, W_;
};

}  // namespace roughgas::structure
