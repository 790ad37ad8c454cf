#pragma once
// The physical model of one replica: what is simulated, in reduced units (M = a = omega0 = 1).
// Plain data; validated by the scene parser before it reaches the engine. Also the physics
// of hard disks that more than the engine needs.
#include <cmath>
#include <numbers>
#include <optional>

namespace roughgas::engine {

// Densest packing of equal disks, pi / (2 sqrt 3).
inline constexpr double kClosePacking = std::numbers::pi / (2.0 * std::numbers::sqrt3);

// Largest box side the cell grid supports: at most 65535 cells per side, each narrower than
// 2 sqrt 2 so that it holds at most 4 disks (engine/cell_grid.hpp). N / area_fraction must
// stay below kMaxBoxLength^2 / pi (about 1.07e10).
inline constexpr double kMaxBoxLength = 65535 * 2.8;
// The same for the 3D cell grid: at most 1023 cells per side, each narrower than 2.8.
inline constexpr double kMaxBoxLength3 = 1023 * 2.8;

// Henderson's pair correlation of hard disks at contact, g(nu) = (1 - 7 nu/16) / (1 - nu)^2;
// 0 <= nu < 1.
inline double henderson_g(double nu) {
  return (1.0 - 7.0 * nu / 16.0) / ((1.0 - nu) * (1.0 - nu));
}
// The Enskog collision rate per particle, 4/sqrt(pi) nu g sqrt(T_tr / M) (M = a = 1), with a
// given contact value g (henderson_g(nu) for the theory's). The one definition: the engine's
// collapse guard, the replica's first sampling interval and the analysis all call it.
inline double enskog_rate(double nu, double g, double T_tr) {
  return 4.0 / std::sqrt(std::numbers::pi) * nu * g * std::sqrt(T_tr);
}

// Hard spheres (dimension 3). The fluid branch ends at freezing, phi ~ 0.494 (Hoover & Ree);
// the scene accepts phi up to kFreezing3, which the lattice start prepares at every N.
inline constexpr double kFreezing3 = 0.494;
// The Carnahan-Starling contact value of hard spheres, g(sigma) = (1 - phi/2) / (1 - phi)^3.
inline double carnahan_starling_g(double phi) {
  const double d = 1.0 - phi;
  return (1.0 - 0.5 * phi) / (d * d * d);
}
// The Enskog collision rate per sphere, 4 n sigma^2 g sqrt(pi T / M) with n = 3 phi / (4 pi)
// and sigma = 2 (M = a = 1): 12/sqrt(pi) phi g sqrt(T_tr).
inline double enskog_rate_3d(double phi, double g, double T_tr) {
  return 12.0 / std::sqrt(std::numbers::pi) * phi * g * std::sqrt(T_tr);
}

struct Driving {
  double f_dr = 100.0;  // kicks per unit time
  double T_dr = 1.0;    // mean rise of the driven temperature per kick
};

struct Model {
  int N = 0;
  int dimension = 2;                  // 2: disks in a square; 3: spheres in a cube
  double area_fraction = 0.0;         // nu = N pi a^2 / L^2 (dimension 2)
  double volume_fraction = 0.0;       // phi = N (4/3) pi a^3 / L^3 (dimension 3)
  double q = 0.4;                     // I = q M a^2
  double r = 1.0;                     // normal restitution, 0..1
  double r_t = -1.0;                  // tangential restitution, -1 (smooth) .. +1 (perfectly rough)
  double tc = 0.0;                    // TC-model duration; 0 = off
  std::optional<Driving> rotational;  // spin kicks: omega += xi, var(xi) = T_dr / q
  std::optional<Driving>
      translational;    // velocity kicks: v += xi, var(xi_x) = T_dr (zero net momentum)
  double T_tr0 = 1.0;   // initial translational temperature (Maxwellian)
  double T_rot0 = 1.0;  // initial rotational temperature (Gaussian spins)

  double box_length() const {
    if (dimension == 3) return std::cbrt(N * (4.0 / 3.0) * std::numbers::pi / volume_fraction);
    return std::sqrt(N * std::numbers::pi / area_fraction);
  }
  // The packing fraction of the model's dimension (nu or phi).
  double packing_fraction() const { return dimension == 3 ? volume_fraction : area_fraction; }
  // The Enskog collision rate per particle at T_tr with the theory's contact value (Henderson
  // in 2D, Carnahan-Starling in 3D).
  double enskog_rate_of(double T_tr) const {
    if (dimension == 3)
      return enskog_rate_3d(volume_fraction, carnahan_starling_g(volume_fraction), T_tr);
    return enskog_rate(area_fraction, henderson_g(area_fraction), T_tr);
  }
  // Rotation matters only when it couples (r_t > -1) or is driven.
  bool has_rotation() const { return r_t > -1.0 || rotational.has_value(); }
};

}  // namespace roughgas::engine
