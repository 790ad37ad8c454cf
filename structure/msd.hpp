#pragma once
// Mean squared displacement in time, following each disk by its stable id through its
// unwrapped position (engine::Snapshot::ux, uy; the replica has the engine track periodic
// images): windows that open at a sampling instant (when none is open) and read the state at
// lags tau_k = lag_grid()[k] * tau_free after it, tau_free the mean free time. Per window
// MSD(tau) = <|r_i(tau) - r_i(0)|^2> over the disks; windows are the units of the error.
// Ballistic at tau << tau_free (MSD = <v^2> tau^2 = 2 T tau^2 in 2D, M = 1), diffusive at
// tau >> tau_free (MSD = 4 D tau + const, Einstein).
#include <vector>

#include "engine/simulation.hpp"
#include "structure/binned.hpp"
#include "structure/lag_windows.hpp"

namespace roughgas::structure {

class MeanSquaredDisplacement : public LagWindows {
 public:
  // 0, 1/64, 1/32, 1/16 .. 1 in steps of 1/16, 1.25 .. 4 in steps of 1/4, 5 .. 32 in steps
  // of 1, 36 .. 64 in steps of 4 (units of tau_free).
  static std::vector<double> lag_grid();
  // The Einstein fit window in units of tau_free: MSD(t) = 4 D t + c over [lo, hi].
  static constexpr double kFitFrom = 16, kFitTo = 64;

  explicit MeanSquaredDisplacement(double tau_free = 0);
  void begin(const engine::Snapshot& s);   // opens a window at s.time (lag 0)
  void record(const engine::Snapshot& s);  // the state at next_time()
  void drop_window();                      // forgets an unfinished window (end of run)

  const BinnedSeries& curve() const { return msd_; }

  // Serialized state (structure/observables.cpp).
  std::vector<double> ref_x_, ref_y_, cur_;
  BinnedSeries msd_;
};

// D from one MSD curve: the least-squares slope of MSD(t) over the lags in [from, to], over
// 4 (2D). NaN with fewer than two lags in the window.
double einstein_D(const std::vector<double>& lags, const std::vector<double>& msd, double from,
                  double to);

}  // namespace roughgas::structure
