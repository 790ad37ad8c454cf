#include "theory/mean_field.hpp"

#include <gsl/gsl_errno.h>
#include <gsl/gsl_odeiv2.h>

#include <algorithm>
#include <cmath>
#include <memory>
#include <numbers>
#include <stdexcept>

#include "engine/model.hpp"

namespace roughgas::theory {
namespace {

void require(bool ok, const char* what) {
  if (!ok) throw std::invalid_argument(std::string("mean-field theory: ") + what);
}

bool all_finite(std::initializer_list<double> xs) {
  return std::all_of(xs.begin(), xs.end(), [](double x) { return std::isfinite(x); });
}

struct OdeParams {
  double A, B, C, G, H, H_tr, rot;
};

int rhs(double /*t*/, const double y[], double dydt[], void* params) {
  const auto& p = *static_cast<const OdeParams*>(params);
  // Clamp: an adaptive trial step may overshoot slightly below zero near T = 0.
  const double t_tr = std::max(y[0], 0.0);
  const double t_rot = std::max(y[1], 0.0);
  const double s = std::sqrt(t_tr);
  dydt[0] = p.G * (-p.A * t_tr * s + p.B * s * t_rot) + p.H_tr;
  dydt[1] = p.rot * p.G * (p.B * t_tr * s - p.C * s * t_rot) + p.H;
  return GSL_SUCCESS;
}

}  // namespace

Coefficients coefficients(double nu, double q, double r, double r_t) {
  require(std::isfinite(nu) && nu > 0.0 && nu < engine::kClosePacking,
          "nu must lie in (0, pi/(2 sqrt 3))");
  require(std::isfinite(q) && q > 0.0, "q must be positive");
  require(std::isfinite(r) && r >= 0.0 && r <= 1.0, "r must lie in [0, 1]");
  require(std::isfinite(r_t) && r_t >= -1.0 && r_t <= 1.0, "r_t must lie in [-1, 1]");
  Coefficients c;
  c.eta = q * (1.0 + r_t) / (2.0 * (1.0 + q));
  c.A = (1.0 - r * r) / 4.0 + c.eta * (1.0 - c.eta) / 2.0;
  c.B = c.eta * c.eta / (2.0 * q);
  c.C = c.eta * (1.0 - c.eta / q) / (2.0 * q);
  c.G = 8.0 * nu * engine::henderson_g(nu) / std::sqrt(std::numbers::pi);
  // Gamma needs A, B > 0; at r_t = -1 (B = 0) the steady state does not exist anyway.
  c.Gamma = (c.A > 0.0 && c.B > 0.0) ? 2.0 * std::sqrt(c.B / c.A) * (c.C - c.B * c.B / c.A) : 0.0;
  return c;
}

Coefficients coefficients_3d(double phi, double q, double r, double r_t) {
  require(std::isfinite(phi) && phi > 0.0 && phi < std::numbers::pi / (3.0 * std::numbers::sqrt2),
          "phi must lie in (0, pi/(3 sqrt 2))");
  require(std::isfinite(q) && q > 0.0, "q must be positive");
  require(std::isfinite(r) && r >= 0.0 && r <= 1.0, "r must lie in [0, 1]");
  require(std::isfinite(r_t) && r_t >= -1.0 && r_t <= 1.0, "r_t must lie in [-1, 1]");
  Coefficients c;
  c.dimension = 3;
  c.rot = 1.0;
  c.rate = 0.75;
  c.eta = q * (1.0 + r_t) / (2.0 * (1.0 + q));
  c.A = (1.0 - r * r) / 4.0 + c.eta * (1.0 - c.eta);
  c.B = c.eta * c.eta / q;
  c.C = c.eta * (1.0 - c.eta / q) / q;
  c.G = 16.0 * phi * engine::carnahan_starling_g(phi) / std::sqrt(std::numbers::pi);
  c.Gamma = (c.A > 0.0 && c.B > 0.0) ? std::sqrt(c.B / c.A) * (c.C - c.B * c.B / c.A) : 0.0;
  return c;
}

namespace {

// With translational driving H_tr > 0 (and spin driving H_dr >= 0): dT_rot/dt = 0 gives
// T_rot = (B/C) T_tr + H_dr/(2 G C sqrt(T_tr)); with it dT_tr/dt = 0 gives
// T_tr^{3/2} = (H_tr + B H_dr/(2C)) / (G (A - B^2/C)).
SteadyState translational_steady_state(const Coefficients& c, double H_dr, double H_tr) {
  SteadyState s;
  if (c.C == 0.0) {  // r_t = -1: B = C = 0, rotation decouples
    if (H_dr > 0.0) {
      s.reason = "rotation decouples (r_t = -1): spin driving makes T_rot grow linearly";
      return s;
    }
    if (!(c.A > 0.0)) {
      s.reason = "no dissipation (r = 1, r_t = -1): T_tr grows as H_tr t; no steady state";
      return s;
    }
    // T_rot keeps its initial value (rotation is decoupled and undriven): reported as 0.
    s.T_tr = std::cbrt(std::pow(H_tr / (c.G * c.A), 2.0));
  } else {
    const double dissipation = c.A - c.B * c.B / c.C;
    if (!(c.C > 0.0) || !(dissipation > 1e-12 * c.A)) {
      s.reason = c.A == c.B && c.B == c.C
                     ? "no dissipation (r = 1, r_t = 1): T_tr and T_rot grow; no steady state"
                     : "A - B^2/C <= 0: the driven state has no steady solution";
      return s;
    }
    s.T_tr = std::cbrt(std::pow((H_tr + c.B * H_dr / (c.rot * c.C)) / (c.G * dissipation), 2.0));
    s.T_rot = c.B / c.C * s.T_tr + H_dr / (c.rot * c.G * c.C * std::sqrt(s.T_tr));
    s.R = s.T_rot / s.T_tr;
  }
  s.collision_rate = c.G * std::sqrt(s.T_tr) * c.rate;
  if (!all_finite({s.T_tr, s.T_rot, s.R, s.collision_rate}) || !(s.T_tr > 0.0)) {
    return {false, "steady state numerically singular", 0, 0, 0, 0};
  }
  s.exists = true;
  return s;
}

}  // namespace

SteadyState steady_state(const Coefficients& c, double H_dr, double H_tr) {
  require(std::isfinite(H_dr) && H_dr >= 0.0, "H_dr must be finite and >= 0");
  require(std::isfinite(H_tr) && H_tr >= 0.0, "H_tr must be finite and >= 0");
  if (H_tr > 0.0) return translational_steady_state(c, H_dr, H_tr);
  SteadyState s;
  if (H_dr == 0.0) {
    s.reason = "undriven (H_dr = 0): no steady state; the gas cools (see cooling)";
    return s;
  }
  if (c.B == 0.0) {
    s.reason = "rotation decouples (r_t = -1): T_rot grows linearly, T_tr cools";
    return s;
  }
  // Gamma is a difference of nearly equal terms at r = 1, r_t = 1: compare with its scale.
  const double gamma_scale = c.rot * std::sqrt(c.B / c.A) * c.C;
  if (!(c.Gamma > 1e-12 * std::abs(gamma_scale))) {
    if (c.A == c.B || std::abs(c.A - c.B) <= 1e-12 * c.A) {
      s.reason =
          "no dissipation (r = 1, r_t = 1): Gamma = 0, T_tr and T_rot grow as H_dr t/3; no "
          "steady state";
    } else {
      s.reason = "Gamma <= 0: the driven state has no steady solution";
    }
    return s;
  }
  const double t_rot = std::cbrt(std::pow(H_dr / (c.G * c.Gamma), 2.0));
  const double R = c.A / c.B;
  const double t_tr = t_rot / R;
  const double rate = c.G * std::sqrt(t_tr) * c.rate;
  if (!all_finite({t_rot, R, t_tr, rate}) || t_tr <= 0.0) {
    s.reason = "steady state numerically singular (parameters too close to r_t = -1)";
    return s;
  }
  s.exists = true;
  s.T_tr = t_tr;
  s.T_rot = t_rot;
  s.R = R;
  s.collision_rate = rate;
  return s;
}

Cooling cooling(const Coefficients& c, double T_tr0) {
  require(std::isfinite(T_tr0) && T_tr0 > 0.0, "T_tr0 must be finite and positive");
  Cooling k;
  k.T_tr0 = T_tr0;
  const double sq = std::sqrt(T_tr0);
  if (c.B == 0.0) {
    // r_t = -1: dT_rot/dt = 0 exactly, T_tr cools with rate G A sqrt(T)/2 by itself.
    if (!(c.A > 0.0)) {
      k.reason = "no dissipation (r = 1, r_t = -1): elastic smooth disks do not cool";
      return k;
    }
    k.exists = true;
    k.tau = 2.0 / (c.G * c.A * sq);
    k.note =
        "rotation decouples (r_t = -1): T_rot stays constant, T_tr follows Haff's law with this "
        "tau; R = T_rot/T_tr grows as (1 + t/tau)^2, no finite homogeneous ratio";
    return k;
  }
  // Positive root of B R^2 - (A - rot C) R - rot B = 0 (rot = 2 disks, 1 spheres), written
  // to avoid cancellation.
  const double d = c.A - c.rot * c.C;
  const double root = std::sqrt(d * d + 4.0 * c.rot * c.B * c.B);
  const double R = d >= 0.0 ? (d + root) / (2.0 * c.B) : 2.0 * c.rot * c.B / (root - d);
  const double dissipation = c.A - c.B * R;
  if (!(dissipation > 1e-12 * (c.A + c.B * R))) {
    k.reason = "no dissipation (r = 1, r_t = 1): energy is conserved, the gas does not cool";
    return k;
  }
  const double tau = 1.0 / ((c.G / 2.0) * dissipation * sq);
  if (!all_finite({R, tau})) {
    k.reason = "cooling state numerically singular";
    return k;
  }
  k.exists = true;
  k.R = R;
  k.tau = tau;
  return k;
}

TheoryPrediction predict(const Inputs& in) {
  TheoryPrediction p;
  p.c = in.dimension == 3 ? coefficients_3d(in.nu, in.q, in.r, in.r_t)
                          : coefficients(in.nu, in.q, in.r, in.r_t);
  p.steady = steady_state(p.c, in.H_dr, in.H_tr);
  p.cooling = cooling(p.c, in.T_tr0);
  return p;
}

Trajectory integrate(const Coefficients& c, double H_dr, double T_tr0, double T_rot0,
                     std::span<const double> times, const OdeOptions& options, double H_tr) {
  require(std::isfinite(H_dr) && H_dr >= 0.0, "H_dr must be finite and >= 0");
  require(std::isfinite(H_tr) && H_tr >= 0.0, "H_tr must be finite and >= 0");
  require(std::isfinite(T_tr0) && T_tr0 >= 0.0 && std::isfinite(T_rot0) && T_rot0 >= 0.0,
          "initial temperatures must be finite and >= 0");
  for (std::size_t i = 0; i < times.size(); ++i) {
    require(std::isfinite(times[i]) && times[i] >= 0.0 && (i == 0 || times[i] >= times[i - 1]),
            "times must be finite, >= 0 and non-decreasing");
  }
  Trajectory out;
  OdeParams params{c.A, c.B, c.C, c.G, H_dr, H_tr, c.rot};
  gsl_odeiv2_system sys{rhs, nullptr, 2, &params};

  double scale = std::max({T_tr0, T_rot0, 1e-300});
  const SteadyState ss = steady_state(c, H_dr, H_tr);
  if (ss.exists) scale = std::max({scale, ss.T_tr, ss.T_rot});
  const double eps_abs = options.eps_abs > 0.0 ? options.eps_abs : 1e-14 * scale;
  double h0 = options.h_start;
  if (!(h0 > 0.0)) {
    // A fraction of the fastest initial relaxation time; the driver adapts from there.
    const double rate = c.G * (c.A + c.B + c.C) * std::sqrt(scale) + (H_dr + H_tr) / scale;
    h0 = std::clamp(1e-3 / std::max(rate, 1e-300), 1e-12, 1e-2);
  }

  std::unique_ptr<gsl_odeiv2_driver, decltype(&gsl_odeiv2_driver_free)> driver(
      gsl_odeiv2_driver_alloc_y_new(&sys, gsl_odeiv2_step_rk8pd, h0, eps_abs, options.eps_rel),
      gsl_odeiv2_driver_free);
  if (!driver) {
    out.message = "gsl_odeiv2_driver_alloc_y_new failed";
    return out;
  }
  if (int st = gsl_odeiv2_driver_set_nmax(
          driver.get(), static_cast<unsigned long>(std::max(options.max_steps, 1L)));
      st != GSL_SUCCESS) {
    out.message = std::string("gsl_odeiv2_driver_set_nmax: ") + gsl_strerror(st);
    return out;
  }

  double t = 0.0;
  double y[2] = {T_tr0, T_rot0};
  for (double ti : times) {
    if (ti > t) {
      const int st = gsl_odeiv2_driver_apply(driver.get(), &t, ti, y);
      if (st != GSL_SUCCESS) {
        out.message =
            "GSL odeiv2 failed before t = " + std::to_string(ti) + ": " + gsl_strerror(st);
        return out;
      }
      if (!all_finite({y[0], y[1]})) {
        out.message = "ODE solution became non-finite before t = " + std::to_string(ti);
        return out;
      }
    }
    out.t.push_back(ti);
    out.T_tr.push_back(std::max(y[0], 0.0));
    out.T_rot.push_back(std::max(y[1], 0.0));
  }
  out.ok = true;
  return out;
}

}  // namespace roughgas::theory
