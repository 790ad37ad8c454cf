#pragma once
// The pair correlation g(r) from contact (r = 2a) to r_max, in bins of dr, from snapshots;
// the contact value g(2a) by extrapolating a quadratic fitted to the first kContactBins bins.
// Each snapshot gives its own curve and contact value (the fit is linear in the counts, so the
// mean of the snapshots' contact values is the contact value of the mean curve).
#include <span>
#include <vector>

#include "engine/simulation.hpp"
#include "structure/binned.hpp"

namespace roughgas::structure {

class PairCorrelation {
 public:
  static constexpr double kRMax = 10.0, kDr = 0.02;  // five diameters, 1 % of one
  static constexpr int kContactBins = 8;             // fit range [2a, 2a + 8 dr)

  PairCorrelation() : g_(bins()) {}
  static std::size_t bins() { return static_cast<std::size_t>((kRMax - 2.0) / kDr + 0.5); }
  static double r_of(std::size_t k) { return 2.0 + (static_cast<double>(k) + 0.5) * kDr; }

  void add(const engine::Snapshot& s);
  // Quadratic least squares through the first kContactBins values at their bin centres,
  // evaluated at r = 2.
  static double contact_value(std::span<const double> g);

  const BinnedSeries& curve() const { return g_; }
  const std::vector<double>& contact_series() const { return contact_; }
  BinnedSeries& curve() { return g_; }
  std::vector<double>& contact_series() { return contact_; }

 private:
  BinnedSeries g_;
  std::vector<double> contact_;  // per snapshot
};

}  // namespace roughgas::structure
