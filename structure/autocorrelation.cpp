#include "structure/autocorrelation.hpp"

namespace roughgas::structure {

std::vector<double> Autocorrelation::lag_grid() {
  std::vector<double> g{0.0};
  for (int k = 1; k <= 16; ++k) g.push_back(k / 16.0);
  for (int k = 5; k <= 16; ++k) g.push_back(k / 4.0);
  for (int k = 5; k <= 32; ++k) g.push_back(k);
  return g;
}

Autocorrelation::Autocorrelation(double tau_free) : LagWindows(lag_grid(), tau_free) {
  v_ = BinnedSeries(lags_.size());
  w_ = BinnedSeries(lags_.size());
}

void Autocorrelation::begin(const engine::Snapshot& s) {
  const std::size_t n = s.x.size();
  ref_vx_.assign(n, 0.0);
  ref_vy_.assign(n, 0.0);
  ref_w_.assign(s.omega.size() == n ? n : 0, 0.0);
  for (std::size_t k = 0; k < n; ++k) {
    const auto i = static_cast<std::size_t>(s.id[k]);
    ref_vx_[i] = s.vx[k];
    ref_vy_[i] = s.vy[k];
    if (!ref_w_.empty()) ref_w_[i] = s.omega[k];
  }
  t0_ = s.time;
  cur_v_.assign(lags_.size(), 0.0);
  cur_w_.assign(lags_.size(), 0.0);
  next_ = 0;
  record(s);
}

void Autocorrelation::record(const engine::Snapshot& s) {
  const std::size_t n = s.x.size();
  double cv = 0, cw = 0;
  for (std::size_t k = 0; k < n; ++k) {
    const auto i = static_cast<std::size_t>(s.id[k]);
    cv += ref_vx_[i] * s.vx[k] + ref_vy_[i] * s.vy[k];
    if (!ref_w_.empty()) cw += ref_w_[i] * s.omega[k];
  }
  cur_v_[next_] = cv / (2.0 * static_cast<double>(n));
  cur_w_[next_] = cw / static_cast<double>(n);
  if (++next_ == lags_.size()) {
    v_.add(cur_v_);
    if (!ref_w_.empty()) w_.add(cur_w_);
    drop_window();
  }
}

void Autocorrelation::drop_window() {
  next_ = 0;
  ref_vx_.clear();
  ref_vy_.clear();
  ref_w_.clear();
  cur_v_.clear();
  cur_w_.clear();
  for (auto* v : {&ref_vx_, &ref_vy_, &ref_w_}) v->shrink_to_fit();
}

}  // namespace roughgas::structure
