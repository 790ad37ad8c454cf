#include "analysis/summarize.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include "analysis/distribution_fits.hpp"
#include "analysis/estimates.hpp"
#include "analysis/homogeneity.hpp"
#include "analysis/structure_summary.hpp"
#include "analysis/version.hpp"
#include "fitting/work_context.hpp"
#include "stats/blocking.hpp"
#include "stats/steady_state.hpp"

namespace roughgas::analysis {

namespace {

// r = 1 with r_t = +-1: no collision dissipates energy.
bool is_elastic(const engine::Model& m) {
  return m.r == 1.0 && (m.r_t == 1.0 || m.r_t == -1.0);
}

using PickFn = double (*)(const SeriesPoint&);

std::vector<double> interval_rates(const ReplicaResult& r, int N, PickFn pick) {
  std::vector<double> out;
  for (std::size_t i = 1; i < r.series.size(); ++i) {
    const double dt = r.series[i].t - r.series[i - 1].t;
    out.push_back((pick(r.series[i]) - pick(r.series[i - 1])) / (N * dt));
  }
  return out;
}

std::vector<double> sampled(const ReplicaResult& r, PickFn pick) {
  std::vector<double> v;
  v.reserve(r.series.size());
  for (const auto& p : r.series) v.push_back(pick(p));
  return v;
}

// Least-squares slope of y(t) over the sampled span.
double slope(const ReplicaResult& r, PickFn pick) {
  const auto& s = r.series;
  double mt = 0, my = 0;
  for (const auto& p : s) mt += p.t, my += pick(p);
  mt /= s.size();
  my /= s.size();
  double sty = 0, stt = 0;
  for (const auto& p : s) sty += (p.t - mt) * (pick(p) - my), stt += (p.t - mt) * (p.t - mt);
  return stt > 0 ? sty / stt : 0.0;
}

double pick_T_tr(const SeriesPoint& p) {
  return p.T_tr;
}
double pick_T_rot(const SeriesPoint& p) {
  return p.T_rot;
}

// The kick cycle: per phase bin, the mean over replicas of each replica's bin mean (T_tr,
// T_rot) or bin kurtosis (K_omega, of the snapshot-scaled spins), error from their spread.
void add_kick_cycle(const Scene& scene, const std::vector<const ReplicaResult*>& ok, Summary& s) {
  if (ok.empty() || ok.front()->kick_cycle.empty()) return;
  KickCycle kc;
  const auto& m = scene.model;
  kc.f_dr = m.rotational ? m.rotational->f_dr : m.translational ? m.translational->f_dr : 0.0;
  if (const auto* c = s.find("collision_rate")) kc.collision_rate = c->value;
  kc.method =
      "one snapshot per sampling interval at a stratified random instant (uniform over the "
      "kick phase), binned by t f_dr mod 1; per bin the mean over replicas of each replica's "
      "bin mean (K_omega: bin kurtosis of the snapshot-scaled spins, times (N+1)/(N-1), the exact "
      "finite-N correction of per-snapshot scaling for a Gaussian); error = replica-spread SE";
  // Per-snapshot scaling biases each snapshot's kurtosis low by 2/(N + 1) (distribution_fits.hpp).
  const double kc_factor = finite_n_kurtosis_factor(m.N, 1);
  const std::size_t bins = ok.front()->kick_cycle.size();
  for (std::size_t b = 0; b < bins; ++b) {
    KickCycleBin out;
    out.phase = {static_cast<double>(b) / bins, static_cast<double>(b + 1) / bins};
    std::vector<double> tr, rot, kw;
    for (const auto* r : ok) {
      if (r->kick_cycle.size() != bins) continue;
      const auto& k = r->kick_cycle[b];
      out.snapshots += k.T_tr.count();
      if (k.T_tr.count() == 0) continue;
      tr.push_back(k.T_tr.mean());
      rot.push_back(k.T_rot.mean());
      if (k.omega_scaled.count() > 1) kw.push_back(kc_factor * k.omega_scaled.kurtosis());
    }
    const auto obs = [&](const std::vector<double>& v) {
      if (v.empty()) return make_observable(NAN, NAN, 0, kc.method);
      const auto e = stats::replica_mean_se(v);
      return make_observable(e.mean, e.available ? e.se : NAN, v.size(), kc.method);
    };
    out.T_tr = obs(tr);
    out.T_rot = obs(rot);
    out.K_omega = obs(kw);
    kc.bins.push_back(std::move(out));
  }
  s.kick_cycle = std::move(kc);
}

void add_means(const Scene& scene, const std::vector<const ReplicaResult*>& ok, Summary& s) {
  const auto& m = scene.model;
  const int N = m.N;
  auto& obs = s.observables;
  const auto put = [&](const char* key, const Estimate& e) {
    obs[key] = make_observable(e.value, e.error, e.replicas, e.method);
  };
  const auto T_tr = estimate(ok, [](const ReplicaResult& r) { return sampled(r, pick_T_tr); });
  put("T_tr", T_tr);
  if (m.has_rotation()) {
    const auto T_rot = estimate(ok, [](const ReplicaResult& r) { return sampled(r, pick_T_rot); });
    put("T_rot", T_rot);
    // R as the ratio of ensemble means; its relative error from the per-sample ratio series.
    const auto ratio = estimate(ok, [](const ReplicaResult& r) {
      return sampled(r, [](const SeriesPoint& p) { return p.T_tr > 0 ? p.T_rot / p.T_tr : 0.0; });
    });
    const double R = T_rot.value / T_tr.value;
    obs["R"] = make_observable(R, ratio.error * R / ratio.value, ratio.replicas,
                               "ratio of ensemble means <T_rot>/<T_tr>; error from the per-sample "
                               "ratio series: " +
                                   ratio.method);
  }
  put("collision_rate", estimate(ok, [N](const ReplicaResult& r) {
        return interval_rates(r, N, [](const SeriesPoint& p) { return 2.0 * p.collisions; });
      }));
  if (m.tc > 0) {
    std::vector<double> f;
    for (const auto* r : ok)
      f.push_back(r->collisions ? double(r->tc_collisions) / double(r->collisions) : 0.0);
    obs["tc_fraction"] = replica_mean(f,
                                      "share of collisions made elastic by the TC model; mean of "
                                      "replica shares, error from their spread");
  }
  // Energy balance: in a steady state dissipation per particle per time equals injection.
  put("dissipation_rate", estimate(ok, [N](const ReplicaResult& r) {
        return interval_rates(r, N, [](const SeriesPoint& p) { return p.dissipated; });
      }));
  if (m.rotational || m.translational) {
    put("injection_rate", estimate(ok, [N](const ReplicaResult& r) {
          return interval_rates(r, N, [](const SeriesPoint& p) { return p.injected; });
        }));
  }
  // Growth rates over the sampled span (a no-steady-state scene shows them clearly).
  const auto growth = [&](const char* key, PickFn pick) {
    std::vector<double> sl;
    for (const auto* r : ok) sl.push_back(slope(*r, pick));
    obs[key] = replica_mean(sl,
                            "least-squares slope over the sampled span, mean of replicas, error "
                            "from their spread");
  };
  growth("dT_tr_dt", pick_T_tr);
  if (m.has_rotation()) growth("dT_rot_dt", pick_T_rot);
}

// Theory first (some scenes have none), then the drift tests on the data: a test that fails
// makes it "not reached", one that cannot decide "inconclusive".
SteadyStateVerdict steady_state(const Scene& scene, const Theory& theory,
                                const std::vector<const ReplicaResult*>& ok, std::size_t failures) {
  std::vector<std::string> reasons;
  auto verdict = stats::Verdict::reached;
  const auto worsen = [&](stats::Verdict v) { verdict = std::max(verdict, v); };
  if (theory.equilibrium) {
    // Nothing is dissipated: an equilibrium, if the data show no drift.
    worsen(stats::Verdict::equilibrium);
    reasons.push_back(
        "undriven elastic gas: energy is conserved, an equilibrium if nothing drifts");
  } else if (!theory.driven) {
    worsen(stats::Verdict::not_reached);
    reasons.push_back("undriven scene: free cooling has no steady state");
  } else if (!theory.prediction.steady.exists) {
    worsen(stats::Verdict::not_reached);
    reasons.push_back("mean-field theory: " + theory.prediction.steady.reason);
  }
  // Driven with intervals shorter than the kick period (m per period, starting on a kick):
  // the tests run on means over whole periods, immune to the sawtooth between kicks.
  const auto& m = scene.model;
  const double f = m.rotational      ? m.rotational->f_dr
                   : m.translational ? m.translational->f_dr
                                     : 0.0;
  const auto per_period = [f](const ReplicaResult& r) -> std::size_t {
    if (!(f > 0) || !(r.sample_interval > 0) || r.sample_interval * f >= 1.0) return 1;
    return static_cast<std::size_t>(std::max(1.0, std::round(1.0 / (f * r.sample_interval))));
  };
  std::size_t m_lo = 0, m_hi = 0;
  for (const auto* r : ok) {
    const auto k = per_period(*r);
    m_lo = m_lo == 0 ? k : std::min(m_lo, k);
    m_hi = std::max(m_hi, k);
  }
  const std::string cycle_note =
      m_hi <= 1 ? std::string()
                : " (tested on means over whole kick periods, " +
                      (m_lo == m_hi ? std::to_string(m_hi)
                                    : std::to_string(m_lo) + "-" + std::to_string(m_hi)) +
                      " samples each)";
  const auto check = [&](PickFn pick, const char* name) {
    std::vector<std::vector<double>> series;
    for (const auto* r : ok)
      series.push_back(stats::cycle_means(sampled(*r, pick), per_period(*r)));
    const auto c = stats::pooled_steady_state(std::span<const std::vector<double>>(series), name);
    reasons.push_back(c.detail + cycle_note);
    worsen(stats::verdict_of(c));
  };
  check(pick_T_tr, "T_tr");
  if (scene.model.has_rotation()) check(pick_T_rot, "T_rot");
  if (failures > 0)
    reasons.push_back(std::to_string(failures) + " replica(s) failed (see replica_failures)");
  SteadyStateVerdict v;
  v.verdict = verdict;
  for (const auto& r : reasons) v.detail += (v.detail.empty() ? "" : "; ") + r;
  return v;
}

}  // namespace

std::optional<stats::Histogram> merged_histogram(std::span<const ReplicaResult> results, bool omega,
                                                 std::span<const int> weights) {
  std::optional<stats::Histogram> out;
  for (std::size_t i = 0; i < results.size(); ++i) {
    const auto& h = omega ? results[i].h_omega : results[i].h_v;
    if (!h || !results[i].ok()) continue;
    const int w = weights.empty() ? 1 : weights[i];
    for (int k = 0; k < w; ++k) {
      if (!out) {
        out = *h;
      } else {
        out->merge(*h);
      }
    }
  }
  return out;
}

Theory theory_for(const Scene& scene) {
  const auto& m = scene.model;
  const double H_rot = m.rotational ? m.rotational->f_dr * m.rotational->T_dr : 0.0;
  // A translational kick draws var(xi_x) = T_dr and removes the mean increment (zero net
  // momentum), so T_tr rises by T_dr (N - 1)/N per kick on average.
  const double H_tr =
      m.translational ? m.translational->f_dr * m.translational->T_dr * (m.N - 1.0) / m.N : 0.0;
  Theory t;
  theory::Inputs in;
  in.dimension = m.dimension;
  in.nu = m.packing_fraction();
  in.q = m.q;
  in.r = m.r;
  in.r_t = m.r_t;
  in.H_dr = H_rot;
  in.H_tr = H_tr;
  in.T_tr0 = m.T_tr0;
  t.prediction = theory::predict(in);
  t.driven = m.rotational || m.translational;
  if (m.translational)
    t.note =
        "mean field assumes molecular chaos and Maxwellian velocities; with translational "
        "driving the measured T_tr lies above it, by 1.2(3) % at r = 0.97 growing to 9.9(2) % "
        "at r = 0.3 (nu = 0.1, r_t = 1; docs/physics.md, Translational driving)";
  if (!t.driven && is_elastic(m)) {
    Equilibrium e;
    // r_t = 1: the energy T_tr + T_rot/2 per particle shared equally by three degrees of
    // freedom; r_t = -1: the spins never change, the translations keep their energy.
    e.T_tr = m.r_t > 0 ? (2.0 * m.T_tr0 + m.T_rot0) / 3.0 : m.T_tr0;
    e.T_rot = m.r_t > 0 ? e.T_tr : m.T_rot0;
    e.R = e.T_tr > 0 ? e.T_rot / e.T_tr : 0.0;
    e.collision_rate = 0.5 * t.prediction.c.G * std::sqrt(e.T_tr);
    t.equilibrium = e;
  }
  return t;
}

Summary summarize(const Scene& scene, std::span<const ReplicaResult> results,
                  const AnalysisOptions& options) {
  Summary s;
  s.version = ::roughgas::version();
  s.scene = scene;
  s.replicas = static_cast<int>(results.size());
  const int first = results.empty() ? 0 : results.front().index;
  const int last = first + s.replicas;
  if (first != 0 || last != scene.run.replicas) s.replica_range = std::pair{first, last};
  s.seed = scene.run.seed;
  s.initial = InitialState{scene.model.T_tr0, scene.model.T_rot0,
                           scene.initial_given ? "scene [initial]"
                                               : "mean-field steady state (homogeneous cooling "
                                                 "ratio when undriven; 1 where neither exists)"};

  std::vector<const ReplicaResult*> ok;
  for (const auto& r : results) {
    if (r.ok() && r.series.size() >= 2) {
      ok.push_back(&r);
    } else {
      s.replica_failures.push_back({r.index, r.ok() ? "too few samples" : r.status});
    }
  }
  s.theory = theory_for(scene);
  if (ok.empty()) {
    s.steady_state = {stats::Verdict::inconclusive, "no replica finished its sampled span"};
    return s;
  }
  add_means(scene, ok, s);
  add_kick_cycle(scene, ok, s);
  s.steady_state = steady_state(scene, s.theory, ok, s.replica_failures.size());
  s.homogeneity = homogeneity_of(scene, s.theory, ok);
  // Bootstraps, toys and jackknives below use the thread pool and report progress.
  const fitting::WorkScope work(options.threads, options.progress);
  add_structure(scene, ok, s);  // [observe] structure and dynamics (structure_summary.hpp)
  add_distribution_fits(scene, results, options, s);
  return s;
}

}  // namespace roughgas::analysis
