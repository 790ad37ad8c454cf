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
// The Enskog collision rate per particle (defined once, in engine/model.hpp).
using engine::enskog_rate;
// Self-diffusion coefficient to first order (Enskog, Maxwellian velocities, molecular chaos),
// M = a = 1, 2D: a tagged disk's velocity relaxes at gamma = omega_E (eta_n + eta_t/2), omega_E
// = enskog_rate(nu, g, T_tr), eta_n = (1 + r)/2, eta_t = q (1 + r_t)/(2 (1 + q)) (the rule of
// engine/collision_rule.hpp; spins uncorrelated with velocities), and D = T_tr / gamma. For
// elastic smooth disks D_E = sqrt(pi T)/(4 nu g) = (1/(2 n sigma g)) sqrt(T/(pi M)), sigma =
// 2a, n = nu/pi (docs/physics.md). Not for the TC model (eta_n then varies per collision).
inline double self_diffusion_first_order(const engine::Model& m, double nu, double g, double T_tr) {
  const double eta_n = 0.5 * (1.0 + m.r);
  const double eta_t = m.r_t > -1.0 ? m.q * (1.0 + m.r_t) / (2.0 * (1.0 + m.q)) : 0.0;
  return T_tr / (enskog_rate(nu, g, T_tr) * (eta_n + 0.5 * eta_t));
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
