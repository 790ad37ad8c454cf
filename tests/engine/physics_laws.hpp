#pragma once
// Reference laws from docs/physics.md, computed independently of the engine.
#include <cmath>
#include <numbers>

namespace roughgas::engine::laws {

inline double henderson_g(double nu) {
  return (1.0 - 7.0 * nu / 16.0) / ((1.0 - nu) * (1.0 - nu));
}
// Enskog collision rate per particle divided by sqrt(T_tr).
inline double enskog(double nu) {
  return 4.0 / std::sqrt(std::numbers::pi) * nu * henderson_g(nu);
}

struct MeanField {
  double eta, A, B, C, G;
  MeanField(double r, double rt, double q, double nu) {
    eta = q * (1 + rt) / (2 * (1 + q));
    A = (1 - r * r) / 4 + eta * (1 - eta) / 2;
    B = eta * eta / (2 * q);
    C = eta * (1 - eta / q) / (2 * q);
    G = 8 * nu * henderson_g(nu) / std::sqrt(std::numbers::pi);
  }
  double Gamma() const { return 2 * std::sqrt(B / A) * (C - B * B / A); }
  double R_steady() const { return A / B; }
  double T_rot_steady(double H) const { return std::cbrt(std::pow(H / (G * Gamma()), 2.0)); }
  double R_hcs() const {
    const double d = A - 2 * C;
    return (d + std::sqrt(d * d + 8 * B * B)) / (2 * B);
  }
  double inv_tau(double T0) const { return 0.5 * G * (A - B * R_hcs()) * std::sqrt(T0); }
};

}  // namespace roughgas::engine::laws
