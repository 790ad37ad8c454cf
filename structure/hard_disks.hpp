#pragma once
// Equilibrium hard disks: Henderson's equation of state and what follows from it, the values
// the structure observables are compared with (elastic smooth disks are equilibrium hard disks).
#include <cmath>
#include <numbers>

#include "engine/model.hpp"

namespace roughgas::structure {

// Compressibility factor Z = P / (n T) = (1 + nu^2/8) / (1 - nu)^2 (Henderson 1975).
inline double henderson_Z(double nu) {
  return (1.0 + nu * nu / 8.0) / ((1.0 - nu) * (1.0 - nu));
}
// S(k -> 0) = n T kappa_T = 1 / (d(nu Z)/d nu) = 1 / (Z + nu dZ/dnu); 0.2086 at nu = 0.34.
inline double henderson_S0(double nu) {
  const double u = 1.0 - nu;
  const double dZ = (nu / 4.0) / (u * u) + 2.0 * (1.0 + nu * nu / 8.0) / (u * u * u);
  return 1.0 / (henderson_Z(nu) + nu * dZ);
}
// The Enskog collision rate per particle, 4/sqrt(pi) nu g sqrt(T_tr / M), with a given contact
// value g (henderson_g(nu) for the theory's).
inline double enskog_rate(double nu, double g, double T_tr) {
  return 4.0 / std::sqrt(std::numbers::pi) * nu * g * std::sqrt(T_tr);
}
// Molecular chaos at contact (Maxwellian pair velocities of temperature T_tr, M = 1): the
// collision-weighted pre-collision normal velocity has density u exp(-u^2 / 4T) / (2T), mean
// sqrt(pi T) and mean square 4 T.
inline double chaos_un_mean(double T_tr) {
  return std::sqrt(std::numbers::pi * T_tr);
}
inline double chaos_un2_mean(double T_tr) {
  return 4.0 * T_tr;
}

}  // namespace roughgas::structure
