// Generalized-normal (stretched-exponential) fits of velocity / spin distributions.
//
// Input data are already scaled by their standard deviation (variance ~ 1) and centred. The
// model is the normalised generalized normal with standard deviation sigma,
//   f(x) = alpha/(2 s Gamma(1/alpha)) exp(-|(x - mu)/s|^alpha),  s = sigma sqrt(G(1/a)/G(3/a)),
// which is the paper's f(x) = A exp(-B |x|^alpha) with
//   B = (Gamma(3/alpha)/Gamma(1/alpha))^{alpha/2} / sigma^alpha,
//   A = alpha Gamma(3/alpha)^{1/2} / (2 sigma Gamma(1/alpha)^{3/2}).
// Nothing here depends on ensemble types: histograms are spans of counts plus their range.
// All functions are thread-safe (one optimiser, one RNG and one GSL workspace per call); the
// process is assumed to have called gsl_set_error_handler_off().
#pragma once

#include <Eigen/Dense>

#include <atomic>
#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <vector>

namespace roughgas::fitting {

// ---- the distribution ---------------------------------------------------------------------
double gennorm_scale(double alpha, double sigma = 1.0);  // s for standard deviation sigma
double gennorm_B(double alpha, double sigma = 1.0);      // the paper's B (x in units of sigma: 1)
double gennorm_A(double alpha, double sigma = 1.0);      // the paper's A
double gennorm_kurtosis(double alpha);                   // Gamma(5/a)Gamma(1/a)/Gamma(3/a)^2
// Inverse of gennorm_kurtosis on [0.2, 20] (clamped at the ends; K <= 1.8 gives 20).
double alpha_from_kurtosis(double kurtosis);

// ---- histograms -----------------------------------------------------------------------------
// n equal-width bins over [lo, hi]; counts may be weighted (non-integer) but not negative.
struct HistogramView {
  std::span<const double> counts;
  double lo = 0.0;
  double hi = 0.0;
};

// If the chosen algorithm stops with a failure, the fit is polished from its best point with
// the other one (and the message and method say so).
enum class FitAlgorithm {
  bobyqa,  // NLopt LN_BOBYQA, derivative-free (default: ~3x fewer likelihood evaluations)
  lbfgs,   // NLopt LD_LBFGS with central-difference gradients
};

struct GennormFitOptions {
  // Fit range [-x_max, x_max]: only bins lying wholly inside it are used (edges within
  // 1e-9 bin widths count as inside). nullopt: all bins. x_min (< x_max) moves the lower end
  // from -x_max to x_min (an asymmetric window, `roughgas report --fit-range`).
  std::optional<double> x_max;
  std::optional<double> x_min;
  bool free_location = false;  // fit mu too (default: fixed at 0, the data are centred)
  FitAlgorithm algorithm = FitAlgorithm::bobyqa;
  std::optional<double> alpha_start;  // default: from the histogram's kurtosis
  std::optional<double> sigma_start;  // default: from the histogram's variance
  double alpha_min = 0.2;
  double alpha_max = 20.0;
  double xtol_rel = 1e-8;
  double ftol_abs = 1e-10;  // on chi2_lambda / 2
  int maxeval = 3000;
  bool compute_covariance = true;
  // A stop request (e.g. set by SIGINT/SIGTERM): once *stop is true the fit ends at its next
  // likelihood evaluation with converged = false and interrupted = true. nullptr: never.
  const std::atomic<bool>* stop = nullptr;
};

struct GennormFitResult {
  double alpha = 0.0;
  double sigma = 0.0;     // standard deviation of the fitted model (units of x)
  double location = 0.0;  // mu (0 unless free_location)
  double scale = 0.0;     // s of the generalized normal
  double A = 0.0;         // paper's parameters for f(x) = A exp(-B |x - mu|^alpha), x units
  double B = 0.0;
  double alpha_error = 0.0;  // sqrt of the covariance diagonal; 0 when !covariance_ok
  double sigma_error = 0.0;
  double location_error = 0.0;
  // Inverse numerical Hessian of the NLL (= chi2_lambda/2) in the order of parameter_names:
  // ("alpha", "sigma"[, "location"]). Empty when the Hessian is not positive definite.
  Eigen::MatrixXd covariance;
  bool covariance_ok = false;
  std::vector<std::string> parameter_names;
  double chi2_lambda = 0.0;  // 2 sum [mu - n + n ln(n/mu)], empty bins included
  int ndf = 0;               // bins used - 1 (normalisation) - free parameters
  int bins_used = 0;
  double events = 0.0;    // counts inside the fit range
  double range_lo = 0.0;  // edges of the bins actually used
  double range_hi = 0.0;
  bool converged = false;
  bool at_bound = false;  // a parameter ended on (or was clamped to) a bound
  int status = 0;         // nlopt_result code (negative: failure)
  std::string message;
  int evaluations = 0;             // objective calls made by NLopt
  int likelihood_evaluations = 0;  // including finite differences and the Hessian
  std::string method;
  bool interrupted = false;  // options.stop ended the fit (message "interrupted")
};

// Default fit: Poisson likelihood over bins with expected counts from CDF differences
// (gsl_cdf_exppow_P below 0, _Q above 0 to avoid cancellation), Baker-Cousins chi2_lambda.
// Normalisation: conditional on the observed total in the fit range (the expected counts sum
// to it); identical to the extended Poisson likelihood with the normalisation profiled out,
// so the normalisation costs one degree of freedom and never biases alpha.
// Throws std::invalid_argument for malformed input (lo >= hi, negative or non-finite counts);
// numerical failures come back as converged = false with a message.
GennormFitResult fit_gennorm(const HistogramView& h, const GennormFitOptions& options = {});
GennormFitResult fit_gennorm(std::span<const double> counts, double lo, double hi,
                             const GennormFitOptions& options = {});
GennormFitResult fit_gennorm(std::span<const std::uint64_t> counts, double lo, double hi,
                             const GennormFitOptions& options = {});

// chi2_lambda of the model (alpha, sigma, location) over the bins the options select.
double gennorm_chi2_lambda(const HistogramView& h, double alpha, double sigma, double location,
                           const GennormFitOptions& options = {});

// ---- unbinned profile likelihood ------------------------------------------------------------
struct UnbinnedFitOptions {
  bool subtract_mean = false;  // centre the samples on their mean first (location not fitted)
  double alpha_min = 0.2;
  double alpha_max = 20.0;
  std::optional<double> alpha_start;        // default: from the sample kurtosis
  const std::atomic<bool>* stop = nullptr;  // as GennormFitOptions::stop
};

struct UnbinnedFitResult {
  double alpha = 0.0;
  double alpha_error = 0.0;  // 1/sqrt(d^2 NLL_profile/d alpha^2); 0 if the curvature is <= 0
  double sigma = 0.0;        // standard deviation of the fitted model
  double scale = 0.0;        // s-hat, s^alpha = (alpha/N) sum |x|^alpha
  double A = 0.0;
  double B = 0.0;
  double nll = 0.0;  // -sum ln f(x_i) at the optimum
  std::size_t n = 0;
  bool converged = false;
  bool at_bound = false;
  std::string message;
  int evaluations = 0;
  std::string method;
  bool interrupted = false;
};

// Profile likelihood in alpha (s profiled in closed form), GSL Brent minimisation.
UnbinnedFitResult fit_gennorm_unbinned(std::span<const double> x,
                                       const UnbinnedFitOptions& options = {});

// ---- the paper's fit (kept for comparison: it is biased) -----------------------------------
enum class LeastSquaresWeights {
  poisson,     // sigma_i = sqrt(n_i) / (N w): bins with n_i = 0 are dropped (default)
  unweighted,  // all bins with equal weight (empty bins included)
};

struct PaperFitOptions {
  std::optional<double> x_max;  // same bin selection as GennormFitOptions::x_max
  std::optional<double> x_min;  // and x_min
  LeastSquaresWeights weights = LeastSquaresWeights::poisson;
  double xtol_rel = 1e-10;
  double ftol_abs = 1e-12;
  int maxeval = 5000;
  const std::atomic<bool>* stop = nullptr;  // as GennormFitOptions::stop
};

struct PaperFitResult {
  double A = 0.0, B = 0.0, alpha = 0.0;
  double A_error = 0.0, B_error = 0.0, alpha_error = 0.0;  // from (J^T W J)^{-1}, unscaled
  double chi2 = 0.0;
  int ndf = 0;  // points - 3
  int points = 0;
  bool converged = false;
  int status = 0;
  std::string message;
  int evaluations = 0;
  std::string method;
  bool interrupted = false;
};

// f(x) = A exp(-B |x|^alpha), A, B, alpha free, least squares on the density
// n_i / (N_total w) at the bin centres (N_total: all counts of the histogram).
PaperFitResult fit_paper_least_squares(const HistogramView& h, const PaperFitOptions& options = {});

// ---- goodness of fit and fit-range systematics ----------------------------------------------
struct GoodnessOfFit {
  bool ok = false;
  std::string message;
  double chi2_observed = 0.0;
  double p_value = 0.0;       // fraction of valid toys with chi2_lambda >= observed
  double p_asymptotic = 0.0;  // chi2 distribution with ndf (valid only for large mu_i)
  int n_toys = 0;
  int n_valid = 0;  // toys whose refit converged
  int n_at_least = 0;
  bool interrupted = false;  // options.stop ended the toys (ok = false)
  double dispersion = 1.0;   // the count dispersion the toys were drawn with (>= 1)
};

// The dispersion phi of a histogram's counts: Var(n_i) / mu_i averaged over the bins of the
// fit's range with mu_i >= 10, the variance from the spread of `units` (histograms of the same
// binning that sum to h, e.g. time blocks of replicas; each unit's expected share is its
// total's). Counts of correlated samples (snapshots a collision apart) are over-dispersed,
// phi > 1; independent samples give phi ~ 1. 1 when fewer than 2 units or no such bin.
double count_dispersion(const HistogramView& h, std::span<const std::vector<double>> units,
                        const GennormFitResult& fit, const GennormFitOptions& options = {});

// Toy Monte Carlo: multinomial histograms with the observed total in range drawn from the
// fitted model (toy t from gsl_rng mt19937 seeded with stream_seed(seed, t)), each refitted
// with the same options (starting at the fitted values), on `threads` threads (<= 0: the
// calling thread's WorkScope, fitting/work_context.hpp); the same bits for any thread count.
// options.stop ends the toys early. Progress ("toys", done, n_toys) goes to the WorkScope.
// With dispersion phi > 1 (count_dispersion) the toys are quasi-Poisson: a toy has n/phi
// counts and its chi2_lambda (homogeneous of degree 1 in counts and mu) is multiplied by phi,
// so that the toys scatter as much as correlated data do; phi < 1 is taken as 1.
GoodnessOfFit toy_goodness_of_fit(const HistogramView& h, const GennormFitResult& fit,
                                  const GennormFitOptions& options = {}, int n_toys = 200,
                                  std::uint64_t seed = 1, int threads = 0, double dispersion = 1.0);

struct RangePoint {
  double x_max = 0.0;
  double alpha = 0.0;
  double alpha_error = 0.0;
  bool converged = false;
};

struct RangeSystematic {
  std::vector<RangePoint> points;
  double spread = 0.0;  // max - min of alpha over converged points: the quoted systematic
  int n_converged = 0;
  bool interrupted = false;  // options.stop ended it (the points so far are kept)
};

// The fit-range scan from the core out: |x| <= 2 sigma (the core, where the distribution is
// nearly Gaussian) to 6 sigma; fit_range_windows adds the histogram's full range.
inline constexpr double kDefaultFitRanges[] = {2.0, 3.0, 4.0, 5.0, 6.0};
// kDefaultFitRanges below the histogram's half-width max(|lo|, hi), then that half-width.
std::vector<double> fit_range_windows(const HistogramView& h);

// alpha against the fit range |x| <= x_max (options.x_max is overridden for each point).
RangeSystematic alpha_vs_fit_range(const HistogramView& h,
                                   std::span<const double> x_max_values = kDefaultFitRanges,
                                   const GennormFitOptions& options = {});

}  // namespace roughgas::fitting
