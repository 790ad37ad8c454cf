#include "structure/structure_factor.hpp"

#include <algorithm>
#include <cmath>
#include <complex>
#include <numbers>

namespace roughgas::structure {

StructureFactor::StructureFactor() {
  for (int my = 0; my <= kMMax; ++my)
    for (int mx = -kMMax; mx <= kMMax; ++mx) {
      if (my == 0 && mx <= 0) continue;  // one of each +-k
      const int m2 = mx * mx + my * my;
      if (m2 > kMMax * kMMax) continue;
      mx_.push_back(mx);
      my_.push_back(my);
      m2_.push_back(m2);
    }
  std::vector<int> all = m2_;
  std::sort(all.begin(), all.end());
  all.erase(std::unique(all.begin(), all.end()), all.end());
  for (int m2 : m2_)
    shell_of_.push_back(
        static_cast<int>(std::lower_bound(all.begin(), all.end(), m2) - all.begin()));
  m2_ = all;
  S_ = BinnedSeries(m2_.size());
}

void StructureFactor::add(const engine::Snapshot& s) {
  using C = std::complex<double>;
  const std::size_t n = s.x.size(), nk = mx_.size();
  const double th = 2.0 * std::numbers::pi / s.box;
  std::vector<C> rho(nk, C(0.0, 0.0));
  // Per particle: exp(i th x)^m for m in [-M, M] and exp(i th y)^m for m in [0, M] by products
  // of exactly computed first powers, refreshed from cos/sin every 8 powers against drift.
  std::vector<C> ex(2 * kMMax + 1), ey(kMMax + 1);
  for (std::size_t j = 0; j < n; ++j) {
    const C e1(std::cos(th * s.x[j]), std::sin(th * s.x[j]));
    const C f1(std::cos(th * s.y[j]), std::sin(th * s.y[j]));
    ex[kMMax] = 1.0;
    ey[0] = 1.0;
    for (int m = 1; m <= kMMax; ++m) {
      if (m % 8 == 0) {
        ex[kMMax + m] = C(std::cos(th * m * s.x[j]), std::sin(th * m * s.x[j]));
        ey[m] = C(std::cos(th * m * s.y[j]), std::sin(th * m * s.y[j]));
      } else {
        ex[kMMax + m] = ex[kMMax + m - 1] * e1;
        ey[m] = ey[m - 1] * f1;
      }
      ex[kMMax - m] = std::conj(ex[kMMax + m]);
    }
    for (std::size_t k = 0; k < nk; ++k) rho[k] += ex[kMMax + mx_[k]] * ey[my_[k]];
  }
  std::vector<double> S(m2_.size(), 0.0), cnt(m2_.size(), 0.0);
  for (std::size_t k = 0; k < nk; ++k) {
    const auto sh = static_cast<std::size_t>(shell_of_[k]);
    S[sh] += std::norm(rho[k]) / static_cast<double>(n);
    cnt[sh] += 1.0;
  }
  for (std::size_t k = 0; k < S.size(); ++k) S[k] /= cnt[k];
  S_.add(S);
  kmin_.push_back(S[0]);  // |m|^2 = 1
}

}  // namespace roughgas::structure
