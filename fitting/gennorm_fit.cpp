#include "fitting/gennorm_fit.hpp"

#include <gsl/gsl_cdf.h>
#include <gsl/gsl_errno.h>
#include <gsl/gsl_min.h>
#include <gsl/gsl_randist.h>
#include <gsl/gsl_rng.h>

#include <nlopt.hpp>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <limits>
#include <memory>
#include <stdexcept>

#include "fitting/seeding.hpp"
#include "fitting/work_context.hpp"

namespace roughgas::fitting {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kTinyProb = 1e-300;  // floor for bin probabilities: keeps ln(mu) finite

void require(bool ok, const char* what) {
  if (!ok) throw std::invalid_argument(std::string("gennorm fit: ") + what);
}

// ln(Gamma(3/a)/Gamma(1/a)) via lgamma: Gamma(1/a) overflows below a ~ 0.006.
double log_ratio31(double a) {
  return std::lgamma(3.0 / a) - std::lgamma(1.0 / a);
}

// Q(1/alpha, (|z|/s)^alpha) / 2: the tail probability beyond |z| of the generalized normal
// with scale s, i.e. gsl_cdf_exppow_P(-|z|, s, alpha) = gsl_cdf_exppow_Q(|z|, s, alpha), with
// ln Gamma(1/alpha) computed once per model evaluation instead of once per edge (GSL's
// general routine costs ~1.3 us per edge; this ~0.15 us). Series for P below u = a + 1,
// Lentz's continued fraction for Q above (Numerical Recipes 6.2); relative accuracy ~1e-15.
// NaN if neither converges (the caller then asks GSL).
double exppow_tail(double z, double scale, double alpha, double lgamma_a) {
  const double a = 1.0 / alpha;
  if (z == 0.0) return 0.5;
  const double L = std::log(std::abs(z) / scale);
  const double u = std::exp(alpha * L);
  if (!std::isfinite(u)) return u > 0 ? 0.0 : 0.5;
  // ln(u^a e^-u / Gamma(a)), with a ln u = L.
  const double log_pref = L - u - lgamma_a;
  constexpr double kEps = 4e-16, kTiny = 1e-300;
  if (u < a + 1.0) {
    double ap = a, del = 1.0 / a, sum = del;
    for (int n = 0; n < 1000; ++n) {
      ap += 1.0;
      del *= u / ap;
      sum += del;
      if (std::abs(del) < std::abs(sum) * kEps) return 0.5 * (1.0 - sum * std::exp(log_pref));
    }
    return std::numeric_limits<double>::quiet_NaN();
  }
  double b = u + 1.0 - a, c = 1.0 / kTiny, d = 1.0 / b, h = d;
  for (int i = 1; i < 1000; ++i) {
    const double an = -i * (i - a);
    b += 2.0;
    d = an * d + b;
    if (std::abs(d) < kTiny) d = kTiny;
    c = b + an / c;
    if (std::abs(c) < kTiny) c = kTiny;
    d = 1.0 / d;
    const double del = d * c;
    h *= del;
    if (std::abs(del - 1.0) < kEps) return 0.5 * std::exp(log_pref) * h;
  }
  return std::numeric_limits<double>::quiet_NaN();
}

void validate(const HistogramView& h) {
  require(!h.counts.empty(), "empty histogram");
  require(std::isfinite(h.lo) && std::isfinite(h.hi) && h.lo < h.hi, "need finite lo < hi");
  double total = 0.0;
  for (double c : h.counts) {
    require(std::isfinite(c) && c >= 0.0, "counts must be finite, >= 0");
    total += c;
  }
  require(std::isfinite(total), "total count overflows");
}

struct Selection {
  std::size_t i0 = 0, i1 = 0;  // bins [i0, i1)
  double w = 0.0;
  double edge(std::size_t j, double lo) const { return lo + static_cast<double>(j) * w; }
};

Selection select_bins(const HistogramView& h, std::optional<double> x_max,
                      std::optional<double> x_min = {}) {
  Selection s;
  const std::size_t n = h.counts.size();
  s.w = (h.hi - h.lo) / static_cast<double>(n);
  s.i0 = 0;
  s.i1 = n;
  const double tol = 1e-9 * s.w;
  if (x_max) {
    require(std::isfinite(*x_max) && (x_min || *x_max > 0.0), "x_max must be positive");
    while (s.i1 > s.i0 && s.edge(s.i1, h.lo) > *x_max + tol) --s.i1;
  }
  if (x_min || x_max) {
    const double lower = x_min ? *x_min : -*x_max;
    require(std::isfinite(lower) && (!x_max || lower < *x_max), "x_min must be below x_max");
    while (s.i0 < s.i1 && s.edge(s.i0, h.lo) < lower - tol) ++s.i0;
  }
  return s;
}

// Expected counts and chi2_lambda for the bins of one selection.
class BinnedModel {
 public:
  BinnedModel(const HistogramView& h, const Selection& sel) {
    const std::size_t nb = sel.i1 - sel.i0;
    edges_.resize(nb + 1);
    for (std::size_t j = 0; j <= nb; ++j) edges_[j] = sel.edge(sel.i0 + j, h.lo);
    counts_.assign(h.counts.begin() + static_cast<std::ptrdiff_t>(sel.i0),
                   h.counts.begin() + static_cast<std::ptrdiff_t>(sel.i1));
    total_ = 0.0;
    for (double c : counts_) total_ += c;
    // Symmetric edges share one tail probability when the location is 0 (halves CDF calls).
    mirror_.assign(nb + 1, -1);
    for (std::size_t j = 0, k = nb; j < k; ++j, --k) {
      if (std::abs(edges_[j] + edges_[k]) <= 1e-9 * sel.w) mirror_[k] = static_cast<int>(j);
    }
    v_.resize(nb + 1);
    pos_.resize(nb + 1);
  }

  std::size_t bins() const { return counts_.size(); }
  double total() const { return total_; }
  const std::vector<double>& counts() const { return counts_; }

  // Normalised bin probabilities over the selection; false on a non-finite CDF value.
  bool probabilities(double alpha, double sigma, double loc, std::vector<double>& p) const {
    const double s = gennorm_scale(alpha, sigma);
    const double lgamma_a = std::lgamma(1.0 / alpha);
    for (std::size_t j = 0; j < edges_.size(); ++j) {
      const double z = edges_[j] - loc;
      pos_[j] = z >= 0.0;
      if (loc == 0.0 && mirror_[j] >= 0 && z != 0.0) {
        v_[j] = v_[static_cast<std::size_t>(mirror_[j])];  // Q(|z|) = P(-|z|)
      } else {
        // The tail beyond |z| (P below 0, Q above): 1 - P would cancel far out.
        v_[j] = exppow_tail(z, s, alpha, lgamma_a);
        if (!std::isfinite(v_[j]))
          v_[j] = pos_[j] ? gsl_cdf_exppow_Q(z, s, alpha) : gsl_cdf_exppow_P(z, s, alpha);
      }
      if (!std::isfinite(v_[j])) return false;
    }
    p.resize(counts_.size());
    double sum = 0.0;
    for (std::size_t i = 0; i < counts_.size(); ++i) {
      double pi;
      if (!pos_[i] && !pos_[i + 1]) {
        pi = v_[i + 1] - v_[i];
      } else if (pos_[i] && pos_[i + 1]) {
        pi = v_[i] - v_[i + 1];
      } else {
        pi = 1.0 - v_[i] - v_[i + 1];
      }
      p[i] = std::max(pi, kTinyProb);
      sum += p[i];
    }
    for (double& pi : p) pi /= sum;
    return true;
  }

  // chi2_lambda / 2 (the NLL up to a constant); NaN if the model cannot be evaluated.
  double half_chi2(double alpha, double sigma, double loc) const {
    if (!probabilities(alpha, sigma, loc, p_)) return std::numeric_limits<double>::quiet_NaN();
    double f = 0.0;
    for (std::size_t i = 0; i < counts_.size(); ++i) {
      const double mu = total_ * p_[i];
      const double n = counts_[i];
      f += mu - n + (n > 0.0 ? n * std::log(n / mu) : 0.0);
    }
    return f;
  }

 private:
  std::vector<double> edges_, counts_;
  double total_ = 0.0;
  std::vector<int> mirror_;
  mutable std::vector<double> v_, p_;
  mutable std::vector<char> pos_;
};

struct Moments {
  double mean = 0.0, var = 0.0, kurt = 3.0;
};

Moments histogram_moments(std::span<const double> counts, double lo, double w) {
  double n = 0.0, s1 = 0.0;
  for (std::size_t i = 0; i < counts.size(); ++i) {
    const double c = lo + (static_cast<double>(i) + 0.5) * w;
    n += counts[i];
    s1 += counts[i] * c;
  }
  Moments m;
  if (!(n > 0.0)) return m;
  m.mean = s1 / n;
  double s2 = 0.0, s4 = 0.0;
  for (std::size_t i = 0; i < counts.size(); ++i) {
    const double d = lo + (static_cast<double>(i) + 0.5) * w - m.mean;
    s2 += counts[i] * d * d;
    s4 += counts[i] * d * d * d * d;
  }
  m.var = s2 / n;
  m.kurt = m.var > 0.0 ? (s4 / n) / (m.var * m.var) : 3.0;
  return m;
}

bool nlopt_converged(int status) {
  return status == nlopt::SUCCESS || status == nlopt::STOPVAL_REACHED ||
         status == nlopt::FTOL_REACHED || status == nlopt::XTOL_REACHED ||
         status == nlopt::ROUNDOFF_LIMITED;
}

std::string nlopt_status_text(int status) {
  switch (status) {
    case nlopt::SUCCESS:
      return "success";
    case nlopt::STOPVAL_REACHED:
      return "stopval reached";
    case nlopt::FTOL_REACHED:
      return "ftol reached";
    case nlopt::XTOL_REACHED:
      return "xtol reached";
    case nlopt::MAXEVAL_REACHED:
      return "maxeval reached (not converged)";
    case nlopt::MAXTIME_REACHED:
      return "maxtime reached (not converged)";
    case nlopt::ROUNDOFF_LIMITED:
      return "roundoff-limited (best point kept)";
    case nlopt::FORCED_STOP:
      return "forced stop";
    case nlopt::INVALID_ARGS:
      return "invalid arguments";
    case nlopt::OUT_OF_MEMORY:
      return "out of memory";
    default:
      return "failure";
  }
}

// NLopt wrapper shared by the binned fits: tracks the best point, records exceptions thrown
// by the function (NLopt would turn them into "nlopt failure"), central-difference gradients.
struct Problem {
  std::function<double(const std::vector<double>&)> f;
  std::function<void(const std::vector<double>&, std::vector<double>&)> analytic_grad;
  std::vector<double> lb, ub;
  int calls = 0;
  int f_evals = 0;
  double best_f = kInf;
  std::vector<double> best_x;
  std::string error;
  const std::atomic<bool>* stop = nullptr;
  bool interrupted = false;

  bool stop_requested() const { return stop && stop->load(std::memory_order_relaxed); }

  double value(const std::vector<double>& x) {
    ++f_evals;
    const double v = f(x);
    if (!std::isfinite(v)) throw std::runtime_error("objective not finite");
    return v;
  }

  static double thunk(const std::vector<double>& x, std::vector<double>& grad, void* data) {
    auto& p = *static_cast<Problem*>(data);
    if (p.stop_requested()) {
      p.interrupted = true;
      throw nlopt::forced_stop();
    }
    try {
      ++p.calls;
      const double fx = p.value(x);
      if (fx < p.best_f) {
        p.best_f = fx;
        p.best_x = x;
      }
      if (!grad.empty()) {
        if (p.analytic_grad) {
          p.analytic_grad(x, grad);
        } else {
          std::vector<double> y = x;
          for (std::size_t j = 0; j < x.size(); ++j) {
            const double h = 1e-5 * std::max(std::abs(x[j]), 0.1);
            const double up = std::min(x[j] + h, p.ub[j]);
            const double dn = std::max(x[j] - h, p.lb[j]);
            y[j] = up;
            const double fu = up > x[j] ? p.value(y) : fx;
            y[j] = dn;
            const double fd = dn < x[j] ? p.value(y) : fx;
            y[j] = x[j];
            grad[j] = (fu - fd) / (up - dn);
          }
        }
      }
      return fx;
    } catch (const nlopt::forced_stop&) {
      throw;
    } catch (const std::exception& e) {
      p.error = e.what();
      throw nlopt::forced_stop();
    }
  }
};

struct Outcome {
  std::vector<double> x;
  double f = kInf;
  int status = nlopt::FAILURE;
  std::string message;
  bool at_bound = false;
};

Outcome minimise(Problem& p, nlopt::algorithm alg, std::vector<double> x0, double xtol_rel,
                 double ftol_abs, int maxeval, const std::vector<double>& step = {}) {
  const unsigned n = static_cast<unsigned>(x0.size());
  nlopt::opt opt(alg, n);  // one optimiser per call: nlopt::opt is not thread-safe
  opt.set_lower_bounds(p.lb);
  opt.set_upper_bounds(p.ub);
  opt.set_xtol_rel(xtol_rel);
  opt.set_ftol_abs(ftol_abs);
  opt.set_maxeval(std::max(maxeval, 1));
  opt.set_min_objective(&Problem::thunk, &p);
  if (!step.empty()) opt.set_initial_step(step);
  for (unsigned j = 0; j < n; ++j) x0[j] = std::clamp(x0[j], p.lb[j], p.ub[j]);
  Outcome out;
  out.x = x0;
  try {
    out.status = opt.optimize(out.x, out.f);
    out.message = nlopt_status_text(out.status);
  } catch (const nlopt::roundoff_limited&) {
    out.status = nlopt::ROUNDOFF_LIMITED;  // optimize() already wrote the best x
    out.message = nlopt_status_text(out.status);
  } catch (const nlopt::forced_stop&) {
    out.status = nlopt::FORCED_STOP;
    out.message = p.interrupted ? std::string("interrupted")
                                : "objective failed: " +
                                      (p.error.empty() ? std::string("forced stop") : p.error);
  } catch (const std::exception& e) {
    out.status = nlopt::FAILURE;
    out.message = e.what() + (p.error.empty() ? std::string() : ": " + p.error);
  }
  if (!p.best_x.empty() && !(out.f <= p.best_f)) {
    out.x = p.best_x;
    out.f = p.best_f;
  }
  // BOBYQA may return a point an ulp outside the bounds.
  for (unsigned j = 0; j < n; ++j) {
    out.x[j] = std::clamp(out.x[j], p.lb[j], p.ub[j]);
    const double tol = 1e-7 * std::max(std::abs(p.ub[j] - p.lb[j]), 1e-300);
    if (out.x[j] - p.lb[j] <= tol || p.ub[j] - out.x[j] <= tol) out.at_bound = true;
  }
  return out;
}

// Numerical Hessian (central differences); false if a step leaves the bounds.
bool hessian(const std::function<double(const std::vector<double>&)>& f,
             const std::vector<double>& x, const std::vector<double>& lb,
             const std::vector<double>& ub, Eigen::MatrixXd& H, int& evals) {
  const std::size_t n = x.size();
  std::vector<double> h(n);
  for (std::size_t j = 0; j < n; ++j) {
    h[j] = 1e-3 * std::max(std::abs(x[j]), 0.1);
    if (x[j] - h[j] < lb[j] || x[j] + h[j] > ub[j]) return false;
  }
  H.resize(static_cast<Eigen::Index>(n), static_cast<Eigen::Index>(n));
  auto at = [&](std::size_t i, double di, std::size_t j, double dj) {
    std::vector<double> y = x;
    y[i] += di;
    y[j] += dj;
    ++evals;
    return f(y);
  };
  ++evals;
  const double f0 = f(x);
  for (std::size_t i = 0; i < n; ++i) {
    const auto ii = static_cast<Eigen::Index>(i);
    H(ii, ii) = (at(i, h[i], i, 0.0) - 2.0 * f0 + at(i, -h[i], i, 0.0)) / (h[i] * h[i]);
    for (std::size_t j = 0; j < i; ++j) {
      const auto jj = static_cast<Eigen::Index>(j);
      H(ii, jj) = (at(i, h[i], j, h[j]) - at(i, h[i], j, -h[j]) - at(i, -h[i], j, h[j]) +
                   at(i, -h[i], j, -h[j])) /
                  (4.0 * h[i] * h[j]);
      H(jj, ii) = H(ii, jj);
    }
  }
  return H.allFinite();
}

}  // namespace

// ---- the distribution ---------------------------------------------------------------------

double gennorm_scale(double alpha, double sigma) {
  return sigma * std::exp(-0.5 * log_ratio31(alpha));
}

double gennorm_B(double alpha, double sigma) {
  return std::exp(0.5 * alpha * log_ratio31(alpha)) / std::pow(sigma, alpha);
}

double gennorm_A(double alpha, double sigma) {
  return alpha * std::exp(0.5 * std::lgamma(3.0 / alpha) - 1.5 * std::lgamma(1.0 / alpha)) /
         (2.0 * sigma);
}

double gennorm_kurtosis(double alpha) {
  return std::exp(std::lgamma(5.0 / alpha) + std::lgamma(1.0 / alpha) -
                  2.0 * std::lgamma(3.0 / alpha));
}

double alpha_from_kurtosis(double kurtosis) {
  double lo = std::log(0.2), hi = std::log(20.0);  // K decreases with alpha
  if (!(kurtosis < gennorm_kurtosis(0.2))) return 0.2;
  if (!(kurtosis > gennorm_kurtosis(20.0))) return 20.0;
  for (int it = 0; it < 80; ++it) {
    const double mid = 0.5 * (lo + hi);
    (gennorm_kurtosis(std::exp(mid)) > kurtosis ? lo : hi) = mid;
  }
  return std::exp(0.5 * (lo + hi));
}

// ---- binned Poisson likelihood --------------------------------------------------------------

double gennorm_chi2_lambda(const HistogramView& h, double alpha, double sigma, double location,
                           const GennormFitOptions& options) {
  validate(h);
  const BinnedModel model(h, select_bins(h, options.x_max, options.x_min));
  return 2.0 * model.half_chi2(alpha, sigma, location);
}

GennormFitResult fit_gennorm(const HistogramView& h, const GennormFitOptions& o) {
  validate(h);
  require(o.alpha_min > 0.0 && o.alpha_min < o.alpha_max, "need 0 < alpha_min < alpha_max");
  const Selection sel = select_bins(h, o.x_max, o.x_min);
  const BinnedModel model(h, sel);
  GennormFitResult r;
  const bool free_loc = o.free_location;
  const int npar = free_loc ? 3 : 2;
  r.parameter_names = {"alpha", "sigma"};
  if (free_loc) r.parameter_names.emplace_back("location");
  r.method =
      std::string("Poisson likelihood over bins, CDF-integrated (Baker-Cousins chi2_lambda, ") +
      "empty bins included), normalised to the counts in range, NLopt " +
      (o.algorithm == FitAlgorithm::lbfgs ? "LD_LBFGS (central-difference gradients)"
                                          : "LN_BOBYQA");
  r.bins_used = static_cast<int>(model.bins());
  r.events = model.total();
  r.range_lo = sel.edge(sel.i0, h.lo);
  r.range_hi = sel.edge(sel.i1, h.lo);
  r.ndf = r.bins_used - 1 - npar;
  if (r.bins_used < npar + 2) {
    r.message = "too few bins in the fit range";
    return r;
  }
  if (!(model.total() > 0.0)) {
    r.message = "no counts in the fit range";
    return r;
  }

  // Start from the moments of the selected bins (kurtosis -> alpha): few iterations needed.
  const std::span<const double> used = model.counts();
  const Moments m = histogram_moments(used, r.range_lo, sel.w);
  const double sigma0 = std::max(std::sqrt(std::max(m.var - sel.w * sel.w / 12.0, 0.0)), sel.w);
  const double s_start = o.sigma_start.value_or(sigma0);
  const double a_start = o.alpha_start.value_or(alpha_from_kurtosis(m.kurt));

  Problem p;
  p.stop = o.stop;
  p.lb = {o.alpha_min, std::min(sigma0, s_start) / 100.0};
  p.ub = {o.alpha_max, std::max(sigma0, s_start) * 100.0};
  std::vector<double> x0 = {std::clamp(a_start, o.alpha_min, o.alpha_max), s_start};
  if (free_loc) {
    p.lb.push_back(r.range_lo);
    p.ub.push_back(r.range_hi);
    x0.push_back(std::clamp(m.mean, r.range_lo, r.range_hi));
  }
  p.f = [&](const std::vector<double>& x) {
    return model.half_chi2(x[0], x[1], free_loc ? x[2] : 0.0);
  };
  // Initial trust region / step: a fraction of the parameters' natural scales.
  std::vector<double> step = {0.05 * x0[0], 0.02 * x0[1]};
  if (free_loc) step.push_back(0.02 * x0[1]);
  const bool lbfgs = o.algorithm == FitAlgorithm::lbfgs;
  Outcome out = minimise(p, lbfgs ? nlopt::LD_LBFGS : nlopt::LN_BOBYQA, x0, o.xtol_rel, o.ftol_abs,
                         o.maxeval, lbfgs ? std::vector<double>{} : step);
  r.message = out.message;
  if (p.interrupted) {
    r.interrupted = true;
    r.status = out.status;
    r.evaluations = p.calls;
    r.likelihood_evaluations = p.f_evals;
    return r;
  }
  if (!nlopt_converged(out.status) && out.status != nlopt::FORCED_STOP && !p.best_x.empty()) {
    // L-BFGS with finite-difference gradients can stop with a generic failure when its line
    // search stalls next to the minimum (and BOBYQA, rarely, vice versa): polish from the
    // best point with the other algorithm.
    const std::vector<double> xb = p.best_x;
    const Outcome polish = minimise(p, lbfgs ? nlopt::LN_BOBYQA : nlopt::LD_LBFGS, xb, o.xtol_rel,
                                    o.ftol_abs, o.maxeval, lbfgs ? step : std::vector<double>{});
    r.message = "NLopt " + std::string(lbfgs ? "LD_LBFGS" : "LN_BOBYQA") + ": " + out.message +
                "; polished with " + (lbfgs ? "LN_BOBYQA" : "LD_LBFGS") + ": " + polish.message;
    r.method += lbfgs ? " + LN_BOBYQA polish" : " + LD_LBFGS polish";
    out = polish;
  }
  r.status = out.status;
  r.evaluations = p.calls;
  r.at_bound = out.at_bound;
  r.interrupted = p.interrupted;
  r.converged =
      !p.interrupted && nlopt_converged(out.status) && std::isfinite(out.f) && !p.best_x.empty();
  if (p.best_x.empty()) return r;
  r.alpha = out.x[0];
  r.sigma = out.x[1];
  r.location = free_loc ? out.x[2] : 0.0;
  r.scale = gennorm_scale(r.alpha, r.sigma);
  r.A = gennorm_A(r.alpha, r.sigma);
  r.B = gennorm_B(r.alpha, r.sigma);
  const double f_min = model.half_chi2(r.alpha, r.sigma, r.location);
  r.chi2_lambda = std::isfinite(f_min) ? 2.0 * f_min : 0.0;
  int hess_evals = 0;
  if (o.compute_covariance && r.converged && !p.stop_requested()) {
    Eigen::MatrixXd H;
    auto safe_f = [&](const std::vector<double>& x) { return p.f(x); };
    if (hessian(safe_f, out.x, p.lb, p.ub, H, hess_evals)) {
      const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(H);
      if (es.info() == Eigen::Success && es.eigenvalues().minCoeff() > 0.0) {
        r.covariance = H.inverse();  // NLL = chi2_lambda/2: its Hessian is the information
        r.covariance_ok = r.covariance.allFinite();
      }
    }
    if (r.covariance_ok) {
      r.alpha_error = std::sqrt(r.covariance(0, 0));
      r.sigma_error = std::sqrt(r.covariance(1, 1));
      if (free_loc) r.location_error = std::sqrt(r.covariance(2, 2));
    } else {
      r.covariance.resize(0, 0);
      r.message += "; covariance unavailable (Hessian not positive definite or at a bound)";
    }
  }
  r.likelihood_evaluations = p.f_evals + hess_evals + 1;
  return r;
}

GennormFitResult fit_gennorm(std::span<const double> counts, double lo, double hi,
                             const GennormFitOptions& options) {
  return fit_gennorm(HistogramView{counts, lo, hi}, options);
}

GennormFitResult fit_gennorm(std::span<const std::uint64_t> counts, double lo, double hi,
                             const GennormFitOptions& options) {
  const std::vector<double> c(counts.begin(), counts.end());
  return fit_gennorm(HistogramView{c, lo, hi}, options);
}

// ---- unbinned profile likelihood ------------------------------------------------------------

UnbinnedFitResult fit_gennorm_unbinned(std::span<const double> x_in, const UnbinnedFitOptions& o) {
  require(o.alpha_min > 0.0 && o.alpha_min < o.alpha_max, "need 0 < alpha_min < alpha_max");
  UnbinnedFitResult r;
  r.method = "unbinned profile likelihood in alpha (s^alpha = (alpha/N) sum |x|^alpha), GSL Brent";
  r.n = x_in.size();
  for (double v : x_in) require(std::isfinite(v), "samples must be finite");
  if (r.n < 3) {
    r.message = "need at least 3 samples";
    return r;
  }
  const double N = static_cast<double>(r.n);
  double mean = 0.0;
  if (o.subtract_mean) {
    for (double v : x_in) mean += v;
    mean /= N;
  }
  std::vector<double> ax(r.n);
  for (std::size_t i = 0; i < r.n; ++i) ax[i] = std::abs(x_in[i] - mean);

  // Profile NLL: N [ln 2 + ln s(a) + lgamma(1/a) - ln a] + N/a, s(a)^a = (a/N) sum |x|^a.
  int evals = 0;
  auto s_hat = [&](double a) {
    double sum = 0.0;
    for (double v : ax) sum += std::pow(v, a);
    return std::pow(a * sum / N, 1.0 / a);
  };
  const auto stopped = [&] { return o.stop && o.stop->load(std::memory_order_relaxed); };
  auto nll = [&](double a) {
    ++evals;
    const double s = s_hat(a);
    if (!(s > 0.0) || !std::isfinite(s)) return kInf;
    return N * (std::log(2.0) + std::log(s) + std::lgamma(1.0 / a) - std::log(a)) + N / a;
  };

  double m2 = 0.0, m4 = 0.0;
  for (double v : ax) {
    m2 += v * v;
    m4 += v * v * v * v;
  }
  const double kurt = m2 > 0.0 ? N * m4 / (m2 * m2) : 3.0;
  if (!(m2 > 0.0)) {
    r.message = "all samples are zero";
    return r;
  }
  // Bracket the minimum by walking downhill from the moment estimate (factor 1.3 steps).
  double b =
      std::clamp(o.alpha_start.value_or(alpha_from_kurtosis(kurt)), o.alpha_min, o.alpha_max);
  const double k = 1.3;
  double a = std::max(b / k, o.alpha_min), c = std::min(b * k, o.alpha_max);
  double fa = nll(a), fb = nll(b), fc = nll(c);
  for (int it = 0; it < 60 && !(fb < fa && fb < fc) && !stopped(); ++it) {
    if (fa <= fb && a > o.alpha_min) {  // move down
      c = b, fc = fb, b = a, fb = fa;
      a = std::max(b / k, o.alpha_min), fa = nll(a);
    } else if (fc <= fb && c < o.alpha_max) {  // move up
      a = b, fa = fb, b = c, fb = fc;
      c = std::min(b * k, o.alpha_max), fc = nll(c);
    } else {
      break;
    }
  }
  if (stopped()) {
    r.interrupted = true;
    r.message = "interrupted";
    r.evaluations = evals;
    return r;
  }
  double best = b;
  if (!(fb < fa && fb < fc)) {
    // No interior bracket: the minimum is on a bound.
    best = fa < fc ? a : c;
    r.at_bound = true;
    r.message = "minimum at the alpha bound";
  } else {
    std::unique_ptr<gsl_min_fminimizer, decltype(&gsl_min_fminimizer_free)> mz(
        gsl_min_fminimizer_alloc(gsl_min_fminimizer_brent), gsl_min_fminimizer_free);
    if (!mz) {
      r.message = "gsl_min_fminimizer_alloc failed";
      return r;
    }
    struct Ctx {
      decltype(nll)* f;
    } ctx{&nll};
    gsl_function F;
    F.function = [](double v, void* d) { return (*static_cast<Ctx*>(d)->f)(v); };
    F.params = &ctx;
    int st = gsl_min_fminimizer_set_with_values(mz.get(), &F, b, fb, a, fa, c, fc);
    int it = 0;
    while (st == GSL_SUCCESS && it++ < 200) {
      if (stopped()) {
        r.interrupted = true;
        r.message = "interrupted";
        r.evaluations = evals;
        return r;
      }
      st = gsl_min_fminimizer_iterate(mz.get());
      if (st != GSL_SUCCESS) break;
      st = gsl_min_test_interval(gsl_min_fminimizer_x_lower(mz.get()),
                                 gsl_min_fminimizer_x_upper(mz.get()), 1e-8, 1e-7);
      if (st == GSL_SUCCESS) {
        r.converged = true;
        break;
      }
      if (st != GSL_CONTINUE) break;
      st = GSL_SUCCESS;
    }
    best = gsl_min_fminimizer_x_minimum(mz.get());
    if (!r.converged) r.message = std::string("GSL Brent did not converge: ") + gsl_strerror(st);
  }
  r.alpha = best;
  r.scale = s_hat(best);
  r.sigma = r.scale * std::exp(0.5 * log_ratio31(best));
  r.A = gennorm_A(best, r.sigma);
  r.B = gennorm_B(best, r.sigma);
  r.nll = nll(best);
  // Curvature of the profile likelihood gives the marginal variance of alpha.
  const double hh = 1e-3 * best;
  if (best - hh >= o.alpha_min && best + hh <= o.alpha_max) {
    const double d2 = (nll(best + hh) - 2.0 * r.nll + nll(best - hh)) / (hh * hh);
    if (d2 > 0.0 && std::isfinite(d2)) r.alpha_error = 1.0 / std::sqrt(d2);
  }
  if (r.converged && r.message.empty()) r.message = "converged";
  r.evaluations = evals;
  return r;
}

// ---- the paper's least-squares fit ---------------------------------------------------------

PaperFitResult fit_paper_least_squares(const HistogramView& h, const PaperFitOptions& o) {
  validate(h);
  PaperFitResult r;
  const bool poisson = o.weights == LeastSquaresWeights::poisson;
  r.method = std::string("least squares on the density at bin centres, f = A exp(-B|x|^alpha), ") +
             (poisson ? "weights 1/n_i (sigma_i = sqrt(n_i)), empty bins dropped" : "unweighted") +
             ", NLopt LD_LBFGS (analytic gradient)";
  const Selection sel = select_bins(h, o.x_max, o.x_min);
  double n_total = 0.0;
  for (double c : h.counts) n_total += c;
  if (!(n_total > 0.0)) {
    r.message = "empty histogram";
    return r;
  }
  const double norm = 1.0 / (n_total * sel.w);
  std::vector<double> xs, ds, ws;
  for (std::size_t i = sel.i0; i < sel.i1; ++i) {
    const double n = h.counts[i];
    if (poisson && !(n > 0.0)) continue;
    xs.push_back(std::abs(h.lo + (static_cast<double>(i) + 0.5) * sel.w));
    ds.push_back(n * norm);
    ws.push_back(poisson ? 1.0 / (n * norm * norm) : 1.0);
  }
  r.points = static_cast<int>(xs.size());
  r.ndf = r.points - 3;
  if (r.points < 4) {
    r.message = "too few points";
    return r;
  }
  const Moments m = histogram_moments(h.counts, h.lo, sel.w);
  const double s0 = std::max(std::sqrt(m.var), sel.w);
  const double a0 = std::clamp(alpha_from_kurtosis(m.kurt), 0.3, 8.0);

  // chi2 and its gradient in (A, B, alpha); |x|^alpha ln|x| -> 0 at x = 0.
  auto eval = [&](const std::vector<double>& t, std::vector<double>* g) {
    double chi2 = 0.0;
    if (g) g->assign(3, 0.0);
    for (std::size_t i = 0; i < xs.size(); ++i) {
      const double xa = xs[i] > 0.0 ? std::pow(xs[i], t[2]) : 0.0;
      const double e = std::exp(-t[1] * xa);
      const double f = t[0] * e;
      const double res = ds[i] - f;
      chi2 += ws[i] * res * res;
      if (g) {
        const double c = -2.0 * ws[i] * res;
        (*g)[0] += c * e;
        (*g)[1] += c * (-xa * f);
        (*g)[2] += c * (xs[i] > 0.0 ? -t[1] * xa * std::log(xs[i]) * f : 0.0);
      }
    }
    return chi2;
  };
  Problem p;
  p.stop = o.stop;
  p.lb = {1e-8, 1e-8, 0.2};
  p.ub = {1e4, 1e4, 20.0};
  p.f = [&](const std::vector<double>& t) { return eval(t, nullptr); };
  p.analytic_grad = [&](const std::vector<double>& t, std::vector<double>& g) { eval(t, &g); };
  const Outcome out = minimise(p, nlopt::LD_LBFGS, {gennorm_A(a0, s0), gennorm_B(a0, s0), a0},
                               o.xtol_rel, o.ftol_abs, o.maxeval);
  r.status = out.status;
  r.message = out.message;
  r.evaluations = p.calls;
  r.interrupted = p.interrupted;
  r.converged = !p.interrupted && nlopt_converged(out.status) && !p.best_x.empty();
  if (p.best_x.empty()) return r;
  r.A = out.x[0];
  r.B = out.x[1];
  r.alpha = out.x[2];
  r.chi2 = eval(out.x, nullptr);
  // Gauss-Newton covariance (J^T W J)^{-1}, not rescaled by chi2/ndf.
  Eigen::Matrix3d JtWJ = Eigen::Matrix3d::Zero();
  for (std::size_t i = 0; i < xs.size(); ++i) {
    const double xa = xs[i] > 0.0 ? std::pow(xs[i], r.alpha) : 0.0;
    const double e = std::exp(-r.B * xa);
    const Eigen::Vector3d J(e, -xa * r.A * e,
                            xs[i] > 0.0 ? -r.B * xa * std::log(xs[i]) * r.A * e : 0.0);
    JtWJ += ws[i] * J * J.transpose();
  }
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(JtWJ);
  if (es.info() == Eigen::Success && es.eigenvalues().minCoeff() > 0.0) {
    const Eigen::Matrix3d cov = JtWJ.inverse();
    r.A_error = std::sqrt(cov(0, 0));
    r.B_error = std::sqrt(cov(1, 1));
    r.alpha_error = std::sqrt(cov(2, 2));
  }
  return r;
}

// ---- goodness of fit and fit-range systematics ----------------------------------------------

double count_dispersion(const HistogramView& h, std::span<const std::vector<double>> units,
                        const GennormFitResult& fit, const GennormFitOptions& options) {
  validate(h);
  if (units.size() < 2 || !fit.converged) return 1.0;
  const Selection sel = select_bins(h, options.x_max, options.x_min);
  const BinnedModel model(h, sel);
  std::vector<double> prob;
  if (!model.probabilities(fit.alpha, fit.sigma, fit.location, prob)) return 1.0;
  const double n = model.total();
  std::vector<double> share;  // each unit's fraction of the counts in range
  for (const auto& u : units) {
    if (u.size() != h.counts.size()) return 1.0;
    double t = 0.0;
    for (std::size_t i = sel.i0; i < sel.i1; ++i) t += u[i];
    share.push_back(n > 0.0 ? t / n : 0.0);
  }
  const double U = static_cast<double>(units.size());
  double sum = 0.0;
  int bins = 0;
  for (std::size_t j = 0; j < prob.size(); ++j) {
    const double mu = n * prob[j];
    if (mu < 10.0) continue;
    const std::size_t i = sel.i0 + j;
    double ss = 0.0;  // residuals from each unit's share of the bin: the total's fluctuation out
    for (std::size_t k = 0; k < units.size(); ++k) {
      const double d = units[k][i] - share[k] * h.counts[i];
      ss += d * d;
    }
    sum += U / (U - 1.0) * ss / (mu * (1.0 - prob[j]));
    ++bins;
  }
  return bins > 0 ? sum / bins : 1.0;
}

GoodnessOfFit toy_goodness_of_fit(const HistogramView& h, const GennormFitResult& fit,
                                  const GennormFitOptions& options, int n_toys, std::uint64_t seed,
                                  int threads, double dispersion) {
  validate(h);
  GoodnessOfFit g;
  const double phi = std::isfinite(dispersion) ? std::max(dispersion, 1.0) : 1.0;
  g.dispersion = phi;
  g.n_toys = std::max(n_toys, 0);
  g.chi2_observed = fit.chi2_lambda;
  if (!fit.converged) {
    g.message = "the fit did not converge";
    return g;
  }
  if (fit.ndf > 0) g.p_asymptotic = gsl_cdf_chisq_Q(fit.chi2_lambda, fit.ndf);
  const Selection sel = select_bins(h, options.x_max, options.x_min);
  const BinnedModel model(h, sel);
  std::vector<double> prob;
  if (!model.probabilities(fit.alpha, fit.sigma, fit.location, prob)) {
    g.message = "model probabilities not finite";
    return g;
  }
  const double n_in = std::round(model.total() / phi);
  if (!(n_in >= 1.0) || n_in > 4.0e9) {
    g.message = "total counts in range must lie in [1, 4e9]";
    return g;
  }
  GennormFitOptions toy_opt = options;
  toy_opt.x_max.reset();
  toy_opt.x_min.reset();
  toy_opt.alpha_start = fit.alpha;
  toy_opt.sigma_start = fit.sigma;
  toy_opt.compute_covariance = false;
  // Toy t draws from its own mt19937 seeded with stream_seed(seed, t) (never 0: seed 0 aliases
  // 4357 there) and writes only its own slot, so any thread count gives the same bits.
  enum : char { kPending, kFailed, kBelow, kAtLeast, kStopped, kNoRng };
  std::vector<char> outcome(static_cast<std::size_t>(g.n_toys), kPending);
  const auto stopped = [&] {
    return options.stop && options.stop->load(std::memory_order_relaxed);
  };
  parallel_for(
      outcome.size(), threads > 0 ? threads : scope_threads(),
      [&](std::size_t t) {
        if (stopped()) {
          outcome[t] = kStopped;
          return;
        }
        std::unique_ptr<gsl_rng, decltype(&gsl_rng_free)> rng(gsl_rng_alloc(gsl_rng_mt19937),
                                                              gsl_rng_free);
        if (!rng) {
          outcome[t] = kNoRng;
          return;
        }
        gsl_rng_set(rng.get(), static_cast<unsigned long>(stream_seed(seed, t)));
        std::vector<unsigned int> n(prob.size());
        std::vector<double> counts(prob.size());
        gsl_ran_multinomial(rng.get(), prob.size(), static_cast<unsigned int>(n_in), prob.data(),
                            n.data());
        std::copy(n.begin(), n.end(), counts.begin());
        const GennormFitResult tf =
            fit_gennorm(HistogramView{counts, fit.range_lo, fit.range_hi}, toy_opt);
        outcome[t] = tf.interrupted                            ? kStopped
                     : !tf.converged                           ? kFailed
                     : phi * tf.chi2_lambda >= fit.chi2_lambda ? kAtLeast
                                                               : kBelow;
      },
      [&](std::size_t done) { report_progress("toys", static_cast<int>(done), g.n_toys); });
  report_progress("toys", g.n_toys, g.n_toys, true);
  for (char o : outcome) {
    if (o == kStopped) {
      g.interrupted = true;
      g.message = "interrupted";
      return g;
    }
    if (o == kNoRng) {
      g.message = "gsl_rng_alloc failed";
      return g;
    }
    if (o == kFailed) continue;
    ++g.n_valid;
    if (o == kAtLeast) ++g.n_at_least;
  }
  if (g.n_valid == 0) {
    g.message = "no toy refit converged";
    return g;
  }
  g.p_value = static_cast<double>(g.n_at_least) / g.n_valid;
  g.ok = true;
  g.message = std::to_string(g.n_valid) + " of " + std::to_string(g.n_toys) + " toys valid";
  return g;
}

std::vector<double> fit_range_windows(const HistogramView& h) {
  const double full = std::max(std::abs(h.lo), std::abs(h.hi));
  std::vector<double> w;
  for (double x : kDefaultFitRanges)
    if (x < full - 1e-9) w.push_back(x);
  w.push_back(full);
  return w;
}

RangeSystematic alpha_vs_fit_range(const HistogramView& h, std::span<const double> x_max_values,
                                   const GennormFitOptions& options) {
  RangeSystematic s;
  double lo = kInf, hi = -kInf;
  for (double xm : x_max_values) {
    GennormFitOptions opt = options;
    opt.x_max = xm;
    opt.x_min.reset();  // symmetric ranges |x| <= xm
    const GennormFitResult f = fit_gennorm(h, opt);
    if (f.interrupted) {
      s.interrupted = true;
      break;
    }
    s.points.push_back({xm, f.alpha, f.alpha_error, f.converged});
    if (f.converged) {
      ++s.n_converged;
      lo = std::min(lo, f.alpha);
      hi = std::max(hi, f.alpha);
    }
  }
  s.spread = s.n_converged > 0 ? hi - lo : 0.0;
  return s;
}

}  // namespace roughgas::fitting
