// Mean-field (two-temperature) theory of the driven rough gas, spin and translational driving
// (docs/physics.md).
//
// Reduced units throughout: M = a = omega0 = T0 = 1. Every result type is free of NaN and
// infinity: a state that does not exist says so with exists = false and a reason, and its
// numeric fields stay 0.
#pragma once

#include <optional>
#include <span>
#include <string>
#include <vector>

namespace roughgas::theory {

// Henderson's pair correlation at contact is engine::henderson_g (engine/model.hpp).

struct Coefficients {
  double eta = 0.0;
  double A = 0.0;
  double B = 0.0;
  double C = 0.0;
  double G = 0.0;      // 8 nu g(nu)/sqrt(pi) in reduced units; G sqrt(T_tr) = 2 omega_E
  double Gamma = 0.0;  // 2 (B/A)^{1/2} (C - B^2/A); 0 where A or B vanish
  // The dimension's prefactors (docs/physics.md, "Three dimensions"): dT_rot/dt carries
  // rot = d_tr/d_rot (2 for disks, 1 for spheres), and omega_E = rate G sqrt(T_tr) (1/2, 3/4).
  int dimension = 2;
  double rot = 2.0;
  double rate = 0.5;
};

// Throws std::invalid_argument for parameters outside their physical range (or non-finite).
Coefficients coefficients(double nu, double q, double r, double r_t);
// Rough spheres (dimension 3) at volume fraction phi: A = (1 - r^2)/4 + eta (1 - eta),
// B = eta^2/q, C = (eta/q)(1 - eta/q), G = 16 phi g_CS(phi)/sqrt(pi) (G sqrt(T_tr) = (4/3)
// omega_E), rot = 1, Gamma = (B/A)^{1/2} (C - B^2/A). Every function below takes either.
Coefficients coefficients_3d(double phi, double q, double r, double r_t);

struct SteadyState {
  bool exists = false;
  std::string reason;  // why it does not exist (empty when it does)
  double T_tr = 0.0;
  double T_rot = 0.0;
  double R = 0.0;               // T_rot / T_tr = A/B
  double collision_rate = 0.0;  // omega_E per particle = G sqrt(T_tr)/2 (both partners count)
};

// H_dr: spin driving (T_rot rises by H_dr per unit time), H_tr: translational driving (T_tr
// rises by H_tr). With H_tr = 0: R = A/B, T_rot = (H_dr/(G Gamma))^{2/3}. With H_tr > 0:
// T_tr^{3/2} = (H_tr + B H_dr/(2C)) / (G (A - B^2/C)), T_rot = (B/C) T_tr + H_dr/(2 G C
// sqrt(T_tr)), so R = B/C under translational driving alone. At r_t = -1 under translational
// driving alone T_tr = (H_tr/(G A))^{2/3} and T_rot (decoupled) is reported as 0.
SteadyState steady_state(const Coefficients& c, double H_dr, double H_tr = 0.0);

// Free cooling (homogeneous cooling state): T_tr(t) = T_tr0/(1 + t/tau)^2 with R = R_HCS.
//
// r_t = -1 (B = C = 0): rotation decouples exactly; T_rot stays constant and T_tr follows
// Haff's law with 1/tau = (G/2) A sqrt(T_tr0) whatever T_rot is. The cooling state exists
// (tau is exact) but there is no finite homogeneous ratio: R = T_rot/T_tr grows as
// (1 + t/tau)^2 (it is the limit r_t -> -1 of R_HCS, which diverges). Then R is nullopt,
// R_finite is false and `note` says so.
// r = 1 with r_t = 1 (or r = 1, r_t = -1): no dissipation, exists = false.
struct Cooling {
  bool exists = false;
  std::string reason;       // why it does not exist (empty when it does)
  std::optional<double> R;  // R_HCS; nullopt when the ratio has no finite HCS value
  double tau = 0.0;         // Haff time for the given T_tr0
  double T_tr0 = 1.0;       // the initial translational temperature tau refers to
  std::string note;         // extra explanation for special cases (r_t = -1)
};

Cooling cooling(const Coefficients& c, double T_tr0 = 1.0);

struct TheoryPrediction {
  Coefficients c;
  SteadyState steady;
  Cooling cooling;
};

// What the theory needs of a scene, by name: the packing and the collision rule, the driving
// rates, and the initial translational temperature (it only sets the cooling time tau).
struct Inputs {
  int dimension = 2;   // 3: spheres, nu is the volume fraction phi
  double nu = 0.0;     // area fraction (3D: volume fraction)
  double q = 0.0;      // reduced moment of inertia
  double r = 1.0;      // normal restitution
  double r_t = -1.0;   // tangential restitution (-1 smooth, 1 perfectly rough)
  double H_dr = 0.0;   // spin driving f_dr T_dr (0: undriven)
  double H_tr = 0.0;   // translational driving (0: none)
  double T_tr0 = 1.0;  // initial translational temperature (for tau)
};

// All of the above at once.
TheoryPrediction predict(const Inputs& in);

// The ODE pair integrated with GSL odeiv2 (rk8pd, adaptive). `times` must be finite,
// non-negative and non-decreasing; the state is reported at each of them (t = 0 is the start).
// Never aborts (the caller is assumed to have called gsl_set_error_handler_off()); on a GSL
// failure ok = false, `message` says why, and the vectors hold the points reached so far.
struct Trajectory {
  bool ok = false;
  std::string message;
  std::vector<double> t;
  std::vector<double> T_tr;
  std::vector<double> T_rot;
};

struct OdeOptions {
  double eps_rel = 1e-10;
  double eps_abs = 0.0;  // 0: 1e-14 times the largest temperature scale of the problem
  double h_start = 0.0;  // 0: chosen from the initial rates
  long max_steps = 10'000'000;
};

Trajectory integrate(const Coefficients& c, double H_dr, double T_tr0, double T_rot0,
                     std::span<const double> times, const OdeOptions& options = {},
                     double H_tr = 0.0);

}  // namespace roughgas::theory
