#include "structure/msd.hpp"

#include <cmath>
#include <stdexcept>

namespace roughgas::structure {

std::vector<double> MeanSquaredDisplacement::lag_grid() {
  std::vector<double> g{0.0, 1.0 / 64, 1.0 / 32};
  for (int k = 1; k <= 16; ++k) g.push_back(k / 16.0);
  for (int k = 5; k <= 16; ++k) g.push_back(k / 4.0);
  for (int k = 5; k <= 32; ++k) g.push_back(k);
  for (int k = 36; k <= 64; k += 4) g.push_back(k);
  return g;
}

MeanSquaredDisplacement::MeanSquaredDisplacement(double tau_free) : LagWindows(lag_grid(), tau_free) {
  msd_ = BinnedSeries(lags_.size());
}

void MeanSquaredDisplacement::begin(const engine::Snapshot& s) {
  const std::size_t n = s.x.size();
  if (s.ux.size() != n || s.uy.size() != n)
    throw std::logic_error("msd: the snapshot has no unwrapped positions");
  ref_x_.assign(n, 0.0);
  ref_y_.assign(n, 0.0);
  for (std::size_t k = 0; k < n; ++k) {
    const auto i = static_cast<std::size_t>(s.id[k]);
    ref_x_[i] = s.ux[k];
    ref_y_[i] = s.uy[k];
  }
  t0_ = s.time;
  cur_.assign(lags_.size(), 0.0);
  next_ = 0;
  record(s);
}

void MeanSquaredDisplacement::record(const engine::Snapshot& s) {
  const std::size_t n = s.x.size();
  double sum = 0;
  for (std::size_t k = 0; k < n; ++k) {
    const auto i = static_cast<std::size_t>(s.id[k]);
    const double dx = s.ux[k] - ref_x_[i], dy = s.uy[k] - ref_y_[i];
    sum += dx * dx + dy * dy;
  }
  cur_[next_] = sum / static_cast<double>(n);
  if (++next_ == lags_.size()) {
    msd_.add(cur_);
    drop_window();
  }
}

void MeanSquaredDisplacement::drop_window() {
  next_ = 0;
  ref_x_.clear();
  ref_y_.clear();
  cur_.clear();
  for (auto* v : {&ref_x_, &ref_y_}) v->shrink_to_fit();
}

double einstein_D(const std::vector<double>& lags, const std::vector<double>& msd, double from,
                  double to) {
  double n = 0, st = 0, sy = 0, stt = 0, sty = 0;
  for (std::size_t k = 0; k < lags.size() && k < msd.size(); ++k) {
    if (lags[k] < from || lags[k] > to) continue;
    n += 1, st += lags[k], sy += msd[k], stt += lags[k] * lags[k], sty += lags[k] * msd[k];
  }
  if (n < 2) return NAN;
  return (n * sty - st * sy) / (n * stt - st * st) / 4.0;
}

}  // namespace roughgas::structure
