#pragma once
// Velocity and spin autocorrelation in time, following each disk by its stable id
// (engine::Snapshot::id): windows that open at a sampling instant (when none is open) and read
// the state at lags tau_k = lag_grid()[k] * tau_free after it, tau_free the mean free time.
// Per window C_v(tau) = <v_i(0).v_i(tau)> / 2 (per component; T_tr / M at tau = 0) and
// C_w(tau) = <w_i(0) w_i(tau)>; windows are the units of the error.
#include <vector>

#include "engine/simulation.hpp"
#include "structure/binned.hpp"
#include "structure/lag_windows.hpp"

namespace roughgas::structure {

class Autocorrelation : public LagWindows {
 public:
  // 0, 1/16 .. 1 in steps of 1/16, 1.25 .. 4 in steps of 1/4, 5 .. 32 in steps of 1.
  static std::vector<double> lag_grid();

  explicit Autocorrelation(double tau_free = 0);
  void begin(const engine::Snapshot& s);   // opens a window at s.time (lag 0)
  void record(const engine::Snapshot& s);  // the state at next_time()
  void drop_window();                      // forgets an unfinished window (end of run)

  const BinnedSeries& velocity() const { return v_; }
  const BinnedSeries& spin() const { return w_; }

  // Serialized state (structure/observables.cpp).
  std::vector<double> ref_vx_, ref_vy_, ref_w_, cur_v_, cur_w_;
  BinnedSeries v_, w_;
};

}  // namespace roughgas::structure
