#include "analysis/summarize.hpp"

#include <cmath>
#include <functional>
#include <string>

#include "analysis/distribution_fits.hpp"
#include "stats/blocking.hpp"
#include "stats/steady_state.hpp"
#include "format/value_error.hpp"
#include "theory/mean_field.hpp"

namespace roughgas::app {

using nlohmann::json;

namespace {

// Replicas are the independent units: fewer than ~10 of them make the error itself uncertain
// by more than 24 %, so one significant digit is quoted then.
int error_digits(std::size_t replicas) {
  return replicas < 10 ? 1 : 2;
}

json value_json(double value, double error, std::size_t replicas, const std::string& method) {
  json j;
  j["value"] = value;
  if (std::isfinite(error)) j["error"] = error;
  j["text"] = format::pdg_text(value, error, error_digits(replicas));
  j["method"] = method;
  return j;
}

// A per-sample series of one replica, reduced to its mean and blocking error.
using SeriesFn = std::function<std::vector<double>(const ReplicaResult&)>;

struct Estimate {
  double value = 0, error = 0, se_between = 0, se_within = 0;
  std::size_t replicas = 0;
  std::vector<double> per_replica;
  bool reliable = true;
  std::string method;
};

Estimate estimate(const std::vector<const ReplicaResult*>& ok, const SeriesFn& series) {
  Estimate e;
  e.replicas = ok.size();
  double within2 = 0;
  int unreliable = 0;
  for (const auto* r : ok) {
    const auto s = series(*r);
    const auto b = stats::blocking_analysis(s);
    e.per_replica.push_back(b.mean);
    within2 += b.se * b.se;
    unreliable += !b.reliable;
  }
  const auto between = stats::replica_mean_se(e.per_replica);
  e.value = between.mean;
  e.se_within = std::sqrt(within2) / static_cast<double>(ok.size());
  e.se_between = between.available ? between.se : NAN;
  e.error = between.available ? std::max(e.se_between, e.se_within) : e.se_within;
  e.reliable = unreliable == 0;
  char buf[256];
  std::snprintf(buf, sizeof buf,
                "mean of %zu replica means; error = larger of replica-spread SE (%.3g) and "
                "within-replica blocking SE (%.3g)%s",
                ok.size(), e.se_between, e.se_within,
                unreliable ? "; blocking plateau not reached in some replicas" : "");
  e.method = buf;
  return e;
}

std::vector<double> interval_rates(const ReplicaResult& r, int N,
                                   double (*pick)(const SeriesPoint&)) {
  std::vector<double> out;
  for (std::size_t i = 1; i < r.series.size(); ++i) {
    const double dt = r.series[i].t - r.series[i - 1].t;
    out.push_back((pick(r.series[i]) - pick(r.series[i - 1])) / (N * dt));
  }
  return out;
}

// Least-squares slope of y(t) over the sampled span.
double slope(const ReplicaResult& r, double (*pick)(const SeriesPoint&)) {
  const auto& s = r.series;
  double mt = 0, my = 0;
  for (const auto& p : s) mt += p.t, my += pick(p);
  mt /= s.size();
  my /= s.size();
  double sty = 0, stt = 0;
  for (const auto& p : s) sty += (p.t - mt) * (pick(p) - my), stt += (p.t - mt) * (p.t - mt);
  return stt > 0 ? sty / stt : 0.0;
}

}  // namespace

std::optional<stats::Histogram> merged_histogram(const std::vector<ReplicaResult>& results,
                                                 bool omega, std::span<const int> weights) {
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

json theory_json(const Scene& scene) {
  const auto& m = scene.model;
  const double H = m.rotational ? m.rotational->f_dr * m.rotational->T_dr : 0.0;
  const auto p = theory::predict(m.area_fraction, m.q, m.r, m.r_t, H, m.T_tr0);
  json j;
  j["coefficients"] = {{"eta", p.c.eta}, {"A", p.c.A}, {"B", p.c.B},
                       {"C", p.c.C},     {"G", p.c.G}, {"Gamma", p.c.Gamma}};
  if (p.steady.exists) {
    j["steady_state"] = {{"exists", true},
                         {"T_tr", p.steady.T_tr},
                         {"T_rot", p.steady.T_rot},
                         {"R", p.steady.R},
                         {"collision_rate", p.steady.collision_rate}};
  } else {
    j["steady_state"] = {{"exists", false}, {"reason", p.steady.reason}};
  }
  if (p.cooling.exists) {
    j["cooling"] = {{"exists", true}, {"tau", p.cooling.tau}, {"T_tr0", p.cooling.T_tr0}};
    // R_HCS has no finite value when rotation decouples; the contract says: absent, not NaN.
    if (p.cooling.R) j["cooling"]["R"] = *p.cooling.R;
    if (!p.cooling.note.empty()) j["cooling"]["note"] = p.cooling.note;
  } else {
    j["cooling"] = {{"exists", false}, {"reason", p.cooling.reason}};
  }
  if (m.translational) {
    j["note"] = "mean-field theory covers rotational driving only; translational driving ignored";
  }
  return j;
}

json summarize(const Scene& scene, const json& resolved_scene,
               const std::vector<ReplicaResult>& results, int first, int last, const Cost& cost,
               const AnalysisOptions& options) {
  const auto& m = scene.model;
  const int N = m.N;
  json s;
  s["version"] = ROUGHGAS_VERSION;
  s["scene"] = resolved_scene;
  s["replicas"] = last - first;
  if (first != 0 || last != scene.run.replicas) s["replica_range"] = {first, last};
  s["seed"] = scene.run.seed;
  s["cost"] = {{"wall_s", cost.wall_s},
               {"cpu_s", cost.cpu_s},
               {"collisions", cost.collisions},
               {"collisions_per_s", cost.wall_s > 0 ? cost.collisions / cost.wall_s : 0.0},
               {"collisions_per_cpu_s", cost.cpu_s > 0 ? cost.collisions / cost.cpu_s : 0.0}};

  std::vector<const ReplicaResult*> ok;
  json failures = json::array();
  for (const auto& r : results) {
    if (r.ok() && r.series.size() >= 2) {
      ok.push_back(&r);
    } else {
      failures.push_back({{"replica", r.index}, {"status", r.ok() ? "too few samples" : r.status}});
    }
  }
  s["replica_failures"] = failures;
  const json theory = theory_json(scene);
  const bool driven = m.rotational || m.translational;
  s["theory"] = driven ? theory["steady_state"] : theory["cooling"];

  json& obs = s["observables"] = json::object();
  if (ok.empty()) {
    s["steady_state"] = {{"reached", false}, {"detail", "no replica finished its sampled span"}};
    return s;
  }
  const bool rotation = m.has_rotation();

  const auto put = [&](const char* key, const Estimate& e) {
    obs[key] = value_json(e.value, e.error, e.replicas, e.method);
  };
  const auto T_tr = estimate(ok, [](const ReplicaResult& r) {
    std::vector<double> v;
    for (const auto& p : r.series) v.push_back(p.T_tr);
    return v;
  });
  put("T_tr", T_tr);
  Estimate T_rot;
  if (rotation) {
    T_rot = estimate(ok, [](const ReplicaResult& r) {
      std::vector<double> v;
      for (const auto& p : r.series) v.push_back(p.T_rot);
      return v;
    });
    put("T_rot", T_rot);
    // R as the ratio of ensemble means; its relative error from the per-sample ratio series.
    const auto ratio = estimate(ok, [](const ReplicaResult& r) {
      std::vector<double> v;
      for (const auto& p : r.series) v.push_back(p.T_tr > 0 ? p.T_rot / p.T_tr : 0.0);
      return v;
    });
    const double R = T_rot.value / T_tr.value;
    obs["R"] = value_json(R, ratio.error * R / ratio.value, ratio.replicas,
                          "ratio of ensemble means <T_rot>/<T_tr>; error from the per-sample "
                          "ratio series: " +
                              ratio.method);
  }
  const auto rate = estimate(ok, [N](const ReplicaResult& r) {
    return interval_rates(r, N, [](const SeriesPoint& p) { return 2.0 * p.collisions; });
  });
  put("collision_rate", rate);
  if (m.tc > 0) {
    std::vector<double> f;
    for (const auto* r : ok)
      f.push_back(r->collisions ? double(r->tc_collisions) / double(r->collisions) : 0.0);
    const auto se = stats::replica_mean_se(f);
    obs["tc_fraction"] = value_json(se.mean, se.available ? se.se : NAN, ok.size(),
                                    "share of collisions made elastic by the TC model; mean of "
                                    "replica shares, error from their spread");
  }
  // Energy balance: in a steady state dissipation per particle per time equals injection.
  const auto diss = estimate(ok, [N](const ReplicaResult& r) {
    return interval_rates(r, N, [](const SeriesPoint& p) { return p.dissipated; });
  });
  put("dissipation_rate", diss);
  if (driven) {
    const auto inj = estimate(ok, [N](const ReplicaResult& r) {
      return interval_rates(r, N, [](const SeriesPoint& p) { return p.injected; });
    });
    put("injection_rate", inj);
  }
  // Growth rates over the sampled span (a no-steady-state scene shows them clearly).
  for (const auto& [key, pick] :
       std::vector<std::pair<const char*, double (*)(const SeriesPoint&)>>{
           {"dT_tr_dt", [](const SeriesPoint& p) { return p.T_tr; }},
           {"dT_rot_dt", [](const SeriesPoint& p) { return p.T_rot; }}}) {
    if (std::string(key) == "dT_rot_dt" && !rotation) continue;
    std::vector<double> sl;
    for (const auto* r : ok) sl.push_back(slope(*r, pick));
    const auto se = stats::replica_mean_se(sl);
    obs[key] = value_json(se.mean, se.available ? se.se : NAN, ok.size(),
                          "least-squares slope over the sampled span, mean of replicas, error "
                          "from their spread");
  }

  // Steady state: theory first (some scenes have none), then the drift test on the data.
  std::vector<std::string> reasons;
  bool reached = true;
  if (!driven) {
    reached = false;
    reasons.push_back("undriven scene: free cooling has no steady state");
  } else if (!theory["steady_state"]["exists"].get<bool>() && !m.translational) {
    reached = false;
    reasons.push_back("mean-field theory: " + theory["steady_state"]["reason"].get<std::string>());
  }
  std::vector<std::vector<double>> trot, ttr;
  for (const auto* r : ok) {
    std::vector<double> a, b;
    for (const auto& p : r->series) a.push_back(p.T_tr), b.push_back(p.T_rot);
    ttr.push_back(std::move(a));
    trot.push_back(std::move(b));
  }
  const auto drift_tr =
      stats::pooled_steady_state(std::span<const std::vector<double>>(ttr), "T_tr");
  reasons.push_back(drift_tr.detail);
  reached = reached && drift_tr.reached;
  if (rotation) {
    const auto drift_rot =
        stats::pooled_steady_state(std::span<const std::vector<double>>(trot), "T_rot");
    reasons.push_back(drift_rot.detail);
    reached = reached && drift_rot.reached;
  }
  if (!failures.empty()) {
    reasons.push_back(std::to_string(failures.size()) +
                      " replica(s) failed (see replica_failures)");
  }
  std::string detail;
  for (const auto& r : reasons) detail += (detail.empty() ? "" : "; ") + r;
  s["steady_state"] = {{"reached", reached}, {"detail", detail}};

  add_distribution_observables(scene, results, ok.size(), options, s);
  return s;
}

}  // namespace roughgas::app
