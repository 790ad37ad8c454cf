#pragma once
// The window schedule shared by the time correlations of tracked disks (autocorrelation, MSD):
// a window opens at a sampling instant t0 and reads the state at t0 + lags[k], lags being a
// grid in units of the mean free time tau_free.
#include <cstddef>
#include <limits>
#include <vector>

namespace roughgas::structure {

struct LagWindows {
  LagWindows() = default;
  LagWindows(const std::vector<double>& grid, double tau_free) : tau_(tau_free) {
    for (double g : grid) lags_.push_back(g * tau_free);
  }
  double tau_free() const { return tau_; }
  const std::vector<double>& lags() const { return lags_; }  // absolute lags
  bool active() const { return next_ > 0 && next_ < lags_.size(); }
  double next_time() const {
    return active() ? t0_ + lags_[next_] : std::numeric_limits<double>::infinity();
  }

  // Serialized state (structure/observables.cpp).
  double tau_ = 0, t0_ = 0;
  std::size_t next_ = 0;  // next lag to record; 0 = no window open
  std::vector<double> lags_;
};

}  // namespace roughgas::structure
