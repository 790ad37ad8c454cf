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

namespace roughgas::engine::laws3 {

// Hard spheres: Carnahan-Starling contact value and the Enskog rate per sphere divided by
// sqrt(T_tr), 4 n sigma^2 g sqrt(pi) with n = 3 phi / (4 pi), sigma = 2 (M = a = 1).
inline double cs_g(double phi) {
  return (1.0 - phi / 2.0) / std::pow(1.0 - phi, 3.0);
}
inline double enskog(double phi) {
  const double n = 3.0 * phi / (4.0 * std::numbers::pi);
  return 4.0 * n * 4.0 * cs_g(phi) * std::sqrt(std::numbers::pi);
}

// The 3D mean field written from Huthmann & Zippelius (1997) / Luding et al. (1998) in the
// form of docs/physics.md: HCS ratio R = h + sqrt(1 + h^2) with
// h = (1+q)^2 / (2q (1+r_t)^2) [1 - r^2 - (1-q)/(1+q) (1 - r_t^2)].
struct MeanField {
  double eta, A, B, C, G;
  MeanField(double r, double rt, double q, double phi) {
    eta = q * (1 + rt) / (2 * (1 + q));
    A = (1 - r * r) / 4 + eta * (1 - eta);
    B = eta * eta / q;
    C = eta / q * (1 - eta / q);
    G = 4.0 / 3.0 * enskog(phi);  // G sqrt(T) = (4/3) omega_E
  }
  static double R_hcs(double r, double rt, double q) {
    const double h = (1 + q) * (1 + q) / (2 * q * (1 + rt) * (1 + rt)) *
                     (1 - r * r - (1 - q) / (1 + q) * (1 - rt * rt));
    return h + std::sqrt(1 + h * h);
  }
  double R_steady() const { return A / B; }
  double inv_tau(double T0, double R) const { return 0.5 * G * (A - B * R) * std::sqrt(T0); }
};

}  // namespace roughgas::engine::laws3
