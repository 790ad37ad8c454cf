#pragma once
// The binary collision rule of rough inelastic disks and spheres (docs/physics.md), M = a = 1.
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

// The rule for rough spheres (dimension 3), with the same coefficients: n = (r1 - r2)/|r1 - r2|,
// the relative velocity of the contact points g = v12 - a (omega1 + omega2) x n, its normal
// part u_n = v12.n restituted by r and its tangential part g_t = g - (g.n) n by r_t. The
// impulse on 1 is J = -(1 + r)/2 u_n n - eta g_t, on 2 it is -J; both spins change by
// -(n x J)/(q a) = (eta/q) n x g_t. Arrays of 3 (x, y, z). Returns the energy dissipated,
// (1 - r^2)/4 u_n^2 + q/(1 + q) (1 - r_t^2)/4 |g_t|^2.
template <bool Rough>
inline double collide3(const CollisionCoeffs& c, const double n[3], double v1[3], double w1[3],
                       double v2[3], double w2[3]) {
  const double gx = v1[0] - v2[0], gy = v1[1] - v2[1], gz = v1[2] - v2[2];
  const double un = gx * n[0] + gy * n[1] + gz * n[2];
  const double jn = c.half_1pr * un;
  double d[3] = {jn * n[0], jn * n[1], jn * n[2]};
  double lost = c.diss_n * un * un;
  if constexpr (Rough) {
    const double sx = w1[0] + w2[0], sy = w1[1] + w2[1], sz = w1[2] + w2[2];
    // g = v12 - s x n; its tangential part (s x n is normal to n).
    const double cx = gx - (sy * n[2] - sz * n[1]);
    const double cy = gy - (sz * n[0] - sx * n[2]);
    const double cz = gz - (sx * n[1] - sy * n[0]);
    const double tx = cx - un * n[0], ty = cy - un * n[1], tz = cz - un * n[2];
    d[0] += c.eta * tx;
    d[1] += c.eta * ty;
    d[2] += c.eta * tz;
    // (eta/q) n x g_t
    const double ax = c.eta_over_q * (n[1] * tz - n[2] * ty);
    const double ay = c.eta_over_q * (n[2] * tx - n[0] * tz);
    const double az = c.eta_over_q * (n[0] * ty - n[1] * tx);
    w1[0] += ax, w1[1] += ay, w1[2] += az;
    w2[0] += ax, w2[1] += ay, w2[2] += az;
    lost += c.diss_t * (tx * tx + ty * ty + tz * tz);
  }
  for (int k = 0; k < 3; ++k) {
    v1[k] -= d[k];
    v2[k] += d[k];
  }
  return lost;
}

}  // namespace roughgas::engine
