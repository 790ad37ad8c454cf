#include "structure/velocity_correlations.hpp"

#include <cmath>

#include "structure/neighbours.hpp"

namespace roughgas::structure {

void VelocityCorrelations::add(const engine::Snapshot& s) {
  const std::size_t n = s.x.size(), B = bins();
  const bool spin = s.omega.size() == n;
  double mx = 0, my = 0, mw = 0;
  for (std::size_t i = 0; i < n; ++i) {
    mx += s.vx[i];
    my += s.vy[i];
    if (spin) mw += s.omega[i];
  }
  mx /= static_cast<double>(n);
  my /= static_cast<double>(n);
  mw /= static_cast<double>(n);
  double T = 0, W = 0;
  for (std::size_t i = 0; i < n; ++i) {
    T += (s.vx[i] - mx) * (s.vx[i] - mx) + (s.vy[i] - my) * (s.vy[i] - my);
    if (spin) W += (s.omega[i] - mw) * (s.omega[i] - mw);
  }
  T /= 2.0 * static_cast<double>(n);
  W /= static_cast<double>(n);
  std::vector<double> cl(B, 0.0), ct(B, 0.0), cw(B, 0.0), cnt(B, 0.0);
  for_pairs(
      s.x, s.y, s.box, kRMax, [&](std::size_t i, std::size_t j, double dx, double dy, double r2) {
        const double r = std::sqrt(r2);
        const double k = (r - 2.0) / kDr;
        const std::size_t b = k <= 0 ? 0 : static_cast<std::size_t>(k);
        const double ux = dx / r, uy = dy / r;
        const double ax = s.vx[i] - mx, ay = s.vy[i] - my, bx = s.vx[j] - mx, by = s.vy[j] - my;
        cl[b] += (ax * ux + ay * uy) * (bx * ux + by * uy);
        ct[b] += (-ax * uy + ay * ux) * (-bx * uy + by * ux);
        if (spin) cw[b] += (s.omega[i] - mw) * (s.omega[j] - mw);
        cnt[b] += 1.0;
      });
  for (std::size_t b = 0; b < B; ++b) {
    const double c = cnt[b] > 0 ? cnt[b] : 1.0;
    cl[b] = T > 0 ? cl[b] / c / T : 0.0;
    ct[b] = T > 0 ? ct[b] / c / T : 0.0;
    cw[b] = W > 0 ? cw[b] / c / W : 0.0;
  }
  L_.add(cl);
  T_.add(ct);
  if (spin) W_.add(cw);
}

}  // namespace roughgas::structure
