#pragma once
// The binary collision rule of rough inelastic disks (docs/physics.md), M = a = 1.
// Header-only so the event loop inlines it and tests can call it directly.
#include "engine/model.hpp"

namespace roughgas::engine {

// Coefficients derived once from (r, r_t, q); `elastic_normal` is the TC-model variant.
struct CollisionCoeffs {
  double half_1pr = 1.0;  // (1 + r) / 2
  double diss_n = 0.0;    // (1 - r^2) / 4: energy lost per u_n^2
  double eta = 0.0;       // q (1 + r_t) / (2 (1 + q))
  double eta_over_q = 0.0;
  double diss_t = 0.0;  // q / (1 + q) (1 - r_t^2) / 4: energy lost per g_t^2

  static CollisionCoeffs make(double r, double r_t, double q) {
    CollisionCoeffs c;
    c.half_1pr = 0.5 * (1.0 + r);
    c.diss_n = 0.25 * (1.0 - r * r);
    c.eta = q * (1.0 + r_t) / (2.0 * (1.0 + q));
    c.eta_over_q = c.eta / q;
    c.diss_t = 0.25 * q / (1.0 + q) * (1.0 - r_t * r_t);
    return c;
  }
  // Same tangential rule, r = 1 in the normal direction.
  CollisionCoeffs elastic_normal() const {
    CollisionCoeffs c = *this;
    c.half_1pr = 1.0;
    c.diss_n = 0.0;
    return c;
  }
};

// Applies the rule to particles 1 and 2 in contact, n = (r1 - r2)/|r1 - r2| (unit).
// Returns the energy dissipated, -dE >= 0, from the exact formula.
// Rough = false: spins are neither read nor written (w1, w2 may be dummies).
template <bool Rough>
inline double collide(const CollisionCoeffs& c, double nx, double ny, double& vx1, double& vy1,
                      double& w1, double& vx2, double& vy2, double& w2) {
  const double gx = vx1 - vx2;
  const double gy = vy1 - vy2;
  const double un = gx * nx + gy * ny;
  const double jn = c.half_1pr * un;
  double dvx = jn * nx;
  double dvy = jn * ny;
  double lost = c.diss_n * un * un;
  if constexpr (Rough) {
    // t = z x n = (-n_y, n_x); slip at the contact point.
    const double gt = -gx * ny + gy * nx - (w1 + w2);
    const double jt = c.eta * gt;
    dvx -= jt * ny;
    dvy += jt * nx;
    const double dw = c.eta_over_q * gt;
    w1 += dw;
    w2 += dw;
    lost += c.diss_t * gt * gt;
  }
  vx1 -= dvx;
  vy1 -= dvy;
  vx2 += dvx;
  vy2 += dvy;
  return lost;
}

}  // namespace roughgas::engine
