#pragma once
// The numbers of one ensemble, typed: what summarize() makes from replica results and what
// reports/ renders. summary.json is this struct written out by the field tables of
// reports/summary_json.cpp, the only file that spells its keys (docs/contracts.md).
#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "scene/scene.hpp"
#include "stats/steady_state.hpp"
#include "theory/mean_field.hpp"

namespace roughgas::analysis {

// summary.json's schema version: raised when a key changes meaning or disappears.
// 3: kurtosis_* (and kick_cycle K_omega) are corrected for the finite-N bias of per-snapshot
// scaling; a2_omega, a2_v added.
inline constexpr int kSchemaVersion = 3;

struct Interval {
  double lo = 0, hi = 0;
};

// Bootstrap over replicas of a fitted quantity.
struct BootstrapRecord {
  Interval interval_68, interval_95;  // BCa, or percentile where BCa is degenerate
  std::string interval_68_kind;       // "BCa" or "percentile (BCa degenerate)"
  Interval percentile_68, basic_68;
  double bias = 0;
  int resamples = 0, resamples_failed = 0;
};

// Shape observables (fitted alpha, kurtosis): the two error estimates whose larger is `error`.
struct ShapeErrorRecord {
  int units = 0, replicas = 0;        // (replica, time-block) units resampled; replicas
  double se_units = 0;                // bootstrap over units, times sqrt(n/(n-1))
  std::optional<double> se_replicas;  // jackknife over replicas (absent without time blocks)
};

// One number a user sees: value, one standard error, PDG text, and how both were obtained.
struct Observable {
  double value = 0;
  std::optional<double> error;  // absent where none can be given (e.g. one replica)
  std::string text;
  std::string method;
  std::optional<BootstrapRecord> bootstrap;     // fitted exponents
  std::optional<double> systematic_fit_range;   // fitted exponents: spread over fit ranges
  std::optional<double> alpha_from_kurtosis;    // kurtoses: the alpha of that kurtosis
  std::optional<ShapeErrorRecord> shape_error;  // fitted exponents and kurtoses
  // Fitted exponents: value(statistical)(fit-range systematic), e.g. "1.535(2)(92)".
  std::optional<std::string> text_with_systematic;
};

// The default (likelihood) fit of one distribution.
struct FitRecord {
  std::string method, message;
  double alpha = 0, alpha_hessian_error = 0, sigma = 0, A = 0, B = 0;
  double chi2_lambda = 0, events = 0;
  int ndf = 0;
  bool converged = false;
  Interval range;
  std::optional<double> p_value_toys;  // toy Monte Carlo goodness of fit
  std::optional<int> toys;
  std::optional<double> toys_dispersion;  // count dispersion the toys were drawn with (>= 1)
};

struct RangePoint {
  double x_max = 0, alpha = 0, alpha_error = 0;
  bool converged = false;
};

// The paper's least-squares fit, kept for comparison.
struct PaperFitRecord {
  double A = 0, B = 0, alpha = 0, chi2 = 0;
  int ndf = 0;
  bool converged = false;
  std::string method;
};

struct DistributionFits {
  FitRecord fit;
  std::vector<RangePoint> alpha_vs_range;  // empty when the default fit did not converge
  std::optional<PaperFitRecord> paper;     // absent when the default fit did not converge
};

struct SteadyStateVerdict {
  stats::Verdict verdict = stats::Verdict::not_reached;  // written as stats::verdict_text
  std::string detail;                                    // the reasons, test by test
  // A steady state: reached, or an equilibrium with no drift.
  bool reached() const {
    return verdict == stats::Verdict::reached || verdict == stats::Verdict::equilibrium;
  }
  const char* text() const { return stats::verdict_text(verdict); }
};

// Free cooling (undriven, dissipative): whether the gas stayed homogeneous
// (analysis/homogeneity.hpp). Per quarter of the sampled span: where it begins (time, and
// collisions per particle since sampling began), R and the Haff slope d T_tr^(-1/2)/dt over
// replicas.
struct HomogeneityQuarter {
  double t_begin = 0, collisions_per_particle = 0;
  std::optional<Observable> R;  // absent for smooth disks (no rotation)
  Observable haff_slope;
  std::optional<Observable> S_k_min;  // observe.structure: S(2 pi/L), grows as the gas clusters
};
struct Homogeneity {
  std::string verdict;  // "homogeneous", "inhomogeneous" or "inconclusive"
  // Inhomogeneous: the beginning of the first quarter that differs from the first.
  std::optional<double> since_t, since_collisions_per_particle;
  std::optional<double> haff_slope_theory;  // mean field: 1/(tau sqrt(T_tr0))
  std::vector<HomogeneityQuarter> quarters;
  std::string detail;  // the evidence: each change and its test
};

struct ReplicaFailure {
  int replica = 0;
  std::string status;
};

struct Cost {
  double wall_s = 0, cpu_s = 0;  // wall_s: the whole run (simulation, analysis and report)
  std::uint64_t collisions = 0;
  // The wall time of each phase: the ensemble, summarize() (fits, bootstrap, toys) and the
  // files (CSVs, figures, report); 0 where unknown (a summary.json of an older version).
  double simulate_s = 0, analyse_s = 0, report_s = 0;
  // Of simulate_s: building the replicas' initial states (wall seconds summed over replicas).
  double prepare_s = 0;
};

struct InitialState {
  double T_tr = 1, T_rot = 1;
  std::string from;
};

// An undriven elastic gas (r = 1, r_t = +-1) conserves its energy: its theory is equilibrium,
// Maxwellian velocities and spins (kurtosis 3, Sonine a2 = 0) at the temperatures its energy
// fixes (r_t = 1: equipartition, T_tr = T_rot = (2 T_tr0 + T_rot0)/3; r_t = -1: the spins
// decouple and both temperatures keep their start), colliding at Enskog's rate.
struct Equilibrium {
  double T_tr = 0, T_rot = 0, R = 0, collision_rate = 0;
  double K = 3, a2 = 0;  // of every velocity and spin component
  std::string distribution = "Maxwellian";
};

// Mean-field theory for one scene (theory_for): the `roughgas theory` output.
struct Theory {
  theory::TheoryPrediction prediction;
  std::optional<Equilibrium> equilibrium;  // undriven elastic scenes
  bool driven = false;  // summary.json's `theory` is the steady state if driven, else cooling
  std::string note;     // e.g. what the theory leaves out for this scene
};

// How alpha_omega and alpha_v are fitted: the binned Poisson likelihood (default, unbiased) or
// the paper's least squares (A, B, alpha free; biased, docs/statistics.md).
enum class FitMethod { likelihood, least_squares };
inline const char* fit_method_name(FitMethod m) {
  return m == FitMethod::least_squares ? "least-squares" : "likelihood";
}
// The method of a name fit_method_name gives; empty for any other text.
inline std::optional<FitMethod> fit_method_from_name(std::string_view name) {
  for (const FitMethod m : {FitMethod::likelihood, FitMethod::least_squares})
    if (name == fit_method_name(m)) return m;
  return std::nullopt;
}

struct AnalysisRecord {
  int bootstrap_resamples = 0, toys = 0;
  // A re-fit (`roughgas report DIR --fit-range/--fit-method`): the window of x/σ (empty: every
  // bin) and the method of the fitted exponents.
  std::optional<std::pair<double, double>> fit_window;
  FitMethod fit_method = FitMethod::likelihood;
};

// The kick cycle (driven scenes, observe.phase = "time"): the snapshots binned by their phase
// t f_dr mod 1 within the kick interval (0: right after a kick), with the instantaneous T_tr,
// T_rot and the spin kurtosis K_omega of each bin (summary.json "kick_cycle").
struct KickCycleBin {
  Interval phase;
  std::uint64_t snapshots = 0;  // over all replicas
  Observable T_tr, T_rot, K_omega;
};
struct KickCycle {
  double f_dr = 0, collision_rate = 0;  // kicks per unit time; collisions per particle
  std::string method;
  std::vector<KickCycleBin> bins;
};

// A curve of the structure and dynamics observables (summary.json "structure"): per point x,
// the value and one standard error, and the comparison value where theory gives one.
struct CurvePoint {
  double x = 0, y = 0, error = 0;
};
struct Curve {
  std::string x, y;    // what the columns are, in words with units
  std::string method;  // how values and errors were obtained
  std::vector<CurvePoint> points;
  std::vector<double> theory;  // one per point, or empty
  std::string theory_label;    // what `theory` is
};
// The theory values the structure observables are compared with, at the scene's nu and the
// measured T_tr; each present only when its observable ran (analysis/structure_summary.cpp).
struct StructureReference {
  std::optional<double> D_enskog;               // first-order self-diffusion
  std::optional<double> S0_henderson;           // S(k -> 0) of equilibrium disks
  std::optional<double> collision_rate_enskog;  // with Henderson's g (3D: Carnahan-Starling)
  std::optional<double> collision_rate_enskog_measured_g;  // with the measured g_contact
  std::optional<double> g_contact_carnahan_starling;       // 3D: equilibrium hard spheres
  std::optional<double> g_contact_henderson;               // 2D: equilibrium hard disks
  std::optional<double> un_mean_chaos;                     // sqrt(pi T_tr)

  // The names (summary.json's keys), in name order: the one list for_each and set walk.
  using Field = std::optional<double> StructureReference::*;
  static constexpr std::pair<std::string_view, Field> kFields[] = {
      {"D_enskog", &StructureReference::D_enskog},
      {"S0_henderson", &StructureReference::S0_henderson},
      {"collision_rate_enskog", &StructureReference::collision_rate_enskog},
      {"collision_rate_enskog_measured_g", &StructureReference::collision_rate_enskog_measured_g},
      {"g_contact_carnahan_starling", &StructureReference::g_contact_carnahan_starling},
      {"g_contact_henderson", &StructureReference::g_contact_henderson},
      {"un_mean_chaos", &StructureReference::un_mean_chaos},
  };
  // f(name, value) for every present value, in name order.
  template <class F>
  void for_each(F&& f) const {
    for (const auto& [name, field] : kFields)
      if (const auto& v = this->*field) f(name, *v);
  }
  // Sets the value called `name`; false when no value has that name.
  bool set(std::string_view name, double v) {
    for (const auto& [n, field] : kFields)
      if (n == name) return (this->*field = v), true;
    return false;
  }
};
struct StructureSummary {
  std::map<std::string, Curve> curves;  // g_r, S_k, number_fluctuations, cluster_sizes, ...
  StructureReference reference;         // theory at the scene's nu and the measured T_tr
};

// run.target: how the ensemble grew toward its target errors (batches of replicas).
struct TargetOutcome {
  struct Item {
    std::string key, wanted_text;  // "alpha_omega", "0.06" or "1%"
    double wanted = 0;             // absolute, at the final value
    std::optional<double> error;   // the final standard error
    bool met = false;
  };
  std::vector<Item> targets;
  std::vector<int> batches;    // replicas after each batch
  std::string stopped_by;      // "every target met" or "run.max_replicas = M reached"
  int predicted_replicas = 0;  // after the first batch, from error ∝ replicas^-1/2
  double predicted_cpu_s = 0;  // that many replicas at the first batch's CPU s per replica
};

struct Summary {
  std::string version;
  Scene scene;  // resolved: every default filled in
  int replicas = 0;
  std::optional<std::pair<int, int>> replica_range;  // a shard: replicas [first, last)
  std::uint64_t seed = 0;
  Cost cost;
  SteadyStateVerdict steady_state;
  std::map<std::string, Observable> observables;  // only what the scene asked for
  std::map<std::string, DistributionFits> fits;   // "omega", "v"
  Theory theory;
  std::vector<ReplicaFailure> replica_failures;
  std::optional<InitialState> initial;
  std::optional<AnalysisRecord> analysis;     // recorded when the caller chose the options
  std::optional<TargetOutcome> target;        // a run that grew toward run.target
  std::optional<StructureSummary> structure;  // [observe] structure and dynamics, when asked
  std::optional<KickCycle> kick_cycle;        // driven, observe.phase = "time"
  std::optional<Homogeneity> homogeneity;     // free cooling

  const Observable* find(const std::string& key) const {
    const auto it = observables.find(key);
    return it == observables.end() ? nullptr : &it->second;
  }
};

// A sweep: one summary per point, in the order run.
struct SweepPoint {
  std::vector<std::pair<std::string, std::string>> values;  // varied key -> value as given
  std::string directory;                                    // relative to the sweep folder
  Summary summary;
};

struct Sweep {
  std::string version;
  std::string scene_path;                      // the scene file the sweep started from
  std::vector<std::vector<std::string>> vary;  // axes; keys of one axis vary together
  std::vector<SweepPoint> points;
};

}  // namespace roughgas::analysis
