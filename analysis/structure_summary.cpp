#include "analysis/structure_summary.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <functional>
#include <map>
#include <numbers>
#include <string>

#include "analysis/estimates.hpp"
#include "engine/model.hpp"
#include "structure/hard_disks.hpp"
#include "structure/lag_windows.hpp"

namespace roughgas::analysis {

namespace {

using structure::BinnedSeries;
using BinnedFn = std::function<const BinnedSeries*(const ReplicaResult&)>;

const char* kCurveMethod =
    "per point: mean over replicas of each replica's mean over its snapshots; error the larger "
    "of the standard error from the replica spread and the one from the snapshot spread "
    "(snapshots taken as independent)";

// One curve from every replica's BinnedSeries: x from xs, value and error as kCurveMethod says.
Curve combine(const std::vector<const ReplicaResult*>& ok, const BinnedFn& get,
              const std::vector<double>& xs, std::string x, std::string y) {
  Curve c;
  c.x = std::move(x);
  c.y = std::move(y);
  c.method = kCurveMethod;
  std::vector<const BinnedSeries*> b;
  for (const auto* r : ok)
    if (const auto* s = get(*r); s && s->n > 0) b.push_back(s);
  if (b.empty()) return c;
  const double R = static_cast<double>(b.size());
  for (std::size_t k = 0; k < xs.size() && k < b[0]->bins(); ++k) {
    double m = 0, w2 = 0;
    for (const auto* s : b) m += s->mean(k), w2 += s->se(k) * s->se(k);
    m /= R;
    double between = 0;
    if (b.size() >= 2) {
      double v = 0;
      for (const auto* s : b) v += (s->mean(k) - m) * (s->mean(k) - m);
      between = std::sqrt(v / (R - 1) / R);
    }
    c.points.push_back({xs[k], m, std::max(between, std::sqrt(w2) / R)});
  }
  return c;
}

// The lags of a time correlation averaged over the replicas that measured it: each replica's
// lags are the grid times its own mean free time (they differ by the replicas' measured
// collision rates, ~0.3 %), so a curve's x is their mean, which makes the mean curve the curve
// at that lag to second order in the spread. Per-replica numbers use the replica's own lags.
struct MeanLags {
  std::vector<double> xs;
  double tau_free = 0;
  std::size_t replicas = 0;
};
MeanLags mean_lags(const std::vector<const ReplicaResult*>& ok,
                   const std::function<const structure::LagWindows*(const ReplicaResult&)>& get,
                   const std::function<bool(const ReplicaResult&)>& measured) {
  MeanLags m;
  m.xs.assign(get(*ok.front())->lags().size(), 0.0);
  for (const auto* r : ok) {
    const auto* w = get(*r);
    if (!measured(*r) || w->lags().size() != m.xs.size()) continue;
    for (std::size_t k = 0; k < m.xs.size(); ++k) m.xs[k] += w->lags()[k];
    m.tau_free += w->tau_free();
    ++m.replicas;
  }
  if (m.replicas == 0) return m;
  for (double& x : m.xs) x /= static_cast<double>(m.replicas);
  m.tau_free /= static_cast<double>(m.replicas);
  return m;
}

Observable point_observable(const Curve& c, std::size_t k, std::size_t replicas,
                            const std::string& what) {
  return make_observable(c.points[k].y, c.points[k].error, replicas, what + "; " + c.method);
}

// ln(C(tau)/C(0)) over the first `n` lags: least-squares slope (minus the initial decay rate).
double initial_decay_rate(const BinnedSeries& b, const std::vector<double>& lags, int n) {
  double st = 0, sy = 0, stt = 0, sty = 0;
  const double c0 = b.mean(0);
  for (int k = 0; k < n; ++k) {
    const auto kk = static_cast<std::size_t>(k);
    const double t = lags[kk], y = std::log(std::max(b.mean(kk), 1e-300) / c0);
    st += t, sy += y, stt += t * t, sty += t * y;
  }
  return -(n * sty - st * sy) / (n * stt - st * st);
}

// First lag where C(tau)/C(0) falls below 1/e, linearly interpolated; NaN when it never does.
double one_over_e_time(const BinnedSeries& b, const std::vector<double>& lags) {
  const double c0 = b.mean(0), e = 1.0 / std::numbers::e;
  for (std::size_t k = 1; k < lags.size(); ++k) {
    const double y0 = b.mean(k - 1) / c0, y1 = b.mean(k) / c0;
    if (y1 < e) return lags[k - 1] + (y0 - e) / (y0 - y1) * (lags[k] - lags[k - 1]);
  }
  return NAN;
}

std::vector<double> iota_x(std::size_t n, double x0, double dx) {
  std::vector<double> x(n);
  for (std::size_t k = 0; k < n; ++k) x[k] = x0 + (static_cast<double>(k) + 0.5) * dx;
  return x;
}

// Value / reference with the relative errors of both in quadrature (taken as independent).
Observable ratio(const Observable& a, double b, double b_rel_error, std::size_t replicas,
                 std::string method) {
  const double v = a.value / b;
  const double ea = a.error ? *a.error / std::abs(a.value) : NAN;
  return make_observable(v, std::abs(v) * std::hypot(ea, b_rel_error), replicas, std::move(method));
}

// What every observable's summary part reads and writes.
struct Context {
  const Scene& scene;
  const std::vector<const ReplicaResult*>& ok;
  const structure::StructureData& d0;  // the first replica's (which parts exist)
  double nu, L, T_tr, T_rel;           // T_rel: relative error of T_tr
  std::size_t R;
  const Observable* rate;  // collision_rate
  std::map<std::string, Observable>& obs;
  StructureSummary& st;

  // An observable from a replica estimate, its method the words `what` and the estimate's own.
  void put(const char* key, const Estimate& e, const std::string& what) {
    obs[key] = make_observable(e.value, e.error, e.replicas, what + "; " + e.method);
  }
};

// A replica's per-snapshot series of one StructureData part.
constexpr auto series = [](auto f) {
  return [f](const ReplicaResult& r) -> std::vector<double> { return f(r.structure); };
};

// observe.structure: g(r), S(k), number fluctuations, contact clusters.
void add_pair_structure(Context& c) {
  const std::vector<const ReplicaResult*>& ok = c.ok;
  const structure::StructureData& d0 = c.d0;
  const double nu = c.nu, L = c.L, T_tr = c.T_tr, T_rel = c.T_rel;
  const std::size_t R = c.R;
  const Observable* rate = c.rate;
  auto& obs = c.obs;
  StructureSummary& st = c.st;
  auto& ref = c.st.reference;
  c.put(
      "g_contact",
      estimate(ok, series([](const structure::StructureData& d) { return d.g->contact_series(); })),
      "pair correlation at contact: quadratic fit to g(r) over [2a, 2.16a] (8 bins of 0.02a) "
      "extrapolated to r = 2a, per snapshot");
  const auto& g = obs["g_contact"];
  st.curves["g_r"] = combine(
      ok, [](const ReplicaResult& r) { return &r.structure.g->curve(); },
      iota_x(structure::PairCorrelation::bins(), 2.0, structure::PairCorrelation::kDr),
      "r / a (bin centre; contact at 2)", "g(r)");
  const bool three = c.scene.model.dimension == 3;
  if (three)
    obs["collision_excess_g"] =
        ratio(g, *ref.g_contact_carnahan_starling, 0, R,
              "g_contact over Carnahan-Starling's (1 - phi/2)/(1 - phi)^3: the part of the "
              "collision excess that the pair correlation at contact explains");
  else
    obs["collision_excess_g"] =
        ratio(g, *ref.g_contact_henderson, 0, R,
              "g_contact over Henderson's (1 - 7 nu/16)/(1 - nu)^2: the part of the collision "
              "excess that the pair correlation at contact explains");
  const double enskog_g =
      three ? engine::enskog_rate_3d(nu, g.value, T_tr) : structure::enskog_rate(nu, g.value, T_tr);
  const double g_rel = g.error ? *g.error / g.value : NAN;
  ref.collision_rate_enskog_measured_g = enskog_g;
  obs["collision_excess_velocity"] =
      ratio(*rate, enskog_g, std::hypot(g_rel, 0.5 * T_rel), R,
            "collision_rate over the Enskog rate with the measured g_contact and T_tr: the "
            "part set by the approach speeds at contact (1 in equilibrium; 2r/(1 + r) under "
            "molecular chaos with the restitution rule, docs/physics.md); errors in quadrature");
  // S(k), number fluctuations and clusters are measured for disks only (structure/observables).
  if (!d0.S) return;

  c.put("S_k_min",
        estimate(ok, series([](const structure::StructureData& d) { return d.S->kmin_series(); })),
        "static structure factor at |k| = 2 pi / L, averaged over its two directions, per "
        "snapshot");
  std::vector<double> kx;
  for (int m2 : d0.S->shell_m2()) kx.push_back(2 * std::numbers::pi * std::sqrt(m2) / L);
  auto& Sk = st.curves["S_k"] = combine(
      ok, [](const ReplicaResult& r) { return &r.structure.S->curve(); }, kx,
      "|k| a (every lattice vector of the box with |m| <= 16, shell averages)", "S(k)");
  Sk.theory.assign(Sk.points.size(), *ref.S0_henderson);
  Sk.theory_label = "equilibrium hard disks at the same nu: S(0) = 1/(Z + nu dZ/dnu), Henderson";

  std::vector<double> lx;
  for (int m : d0.nf->divisions()) lx.push_back(L / m / 2.0);
  auto& nf = st.curves["number_fluctuations"] = combine(
      ok, [](const ReplicaResult& r) { return &r.structure.nf->curve(); }, lx,
      "sub-box side l / (2a) (the box cut into m x m squares)", "var(n) / <n>");
  for (int m : d0.nf->divisions())
    nf.theory.push_back(*ref.S0_henderson * (1.0 - 1.0 / (double(m) * m)));
  nf.theory_label =
      "equilibrium hard disks, large sub-boxes: S(0) (1 - l^2/L^2) (surface terms left out)";
  if (!nf.points.empty()) {
    const auto& p = nf.points.front();
    obs["number_fluctuations_largest"] = make_observable(
        p.y, p.error, R, "var(n)/<n> in the largest sub-boxes (l = L/2); " + nf.method);
  }

  c.put("cluster_mean_size", estimate(ok, series([](const structure::StructureData& d) {
                                        return d.clusters->mean_size_series();
                                      })),
        "particle-weighted mean size sum s^2 / N of contact clusters (gap < 0.1a), per "
        "snapshot");
  c.put("cluster_largest_fraction", estimate(ok, series([](const structure::StructureData& d) {
                                               return d.clusters->largest_series();
                                             })),
        "largest contact cluster (gap < 0.1a) over N, per snapshot");
  Curve cs;
  cs.x = "cluster size s (disks with gap < 0.1a joined)";
  cs.y = "clusters of size s per snapshot";
  cs.method = "pooled over the replicas' snapshots; error sqrt(count) (Poisson) per snapshot";
  std::vector<double> counts(structure::ContactClusters::kSizes + 1, 0.0);
  double snaps = 0;
  for (const auto* r : ok) {
    const auto& c = r->structure.clusters->counts();
    for (std::size_t k = 0; k < counts.size(); ++k) counts[k] += static_cast<double>(c[k]);
    snaps += static_cast<double>(r->structure.clusters->mean_size_series().size());
  }
  for (std::size_t k = 0; k < counts.size(); ++k)
    if (counts[k] > 0 && snaps > 0)
      cs.points.push_back(
          {static_cast<double>(k + 1), counts[k] / snaps, std::sqrt(counts[k]) / snaps});
  st.curves["cluster_sizes"] = std::move(cs);
}

// observe.velocity_correlations: C_L, C_T, C_omega in space.
void add_velocity_correlations(Context& c) {
  const Scene& scene = c.scene;
  const std::vector<const ReplicaResult*>& ok = c.ok;
  const std::size_t R = c.R;
  auto& obs = c.obs;
  StructureSummary& st = c.st;
  const auto xs =
      iota_x(structure::VelocityCorrelations::bins(), 2.0, structure::VelocityCorrelations::kDr);
  const double offset = -1.0 / (scene.model.N - 1.0);
  const auto add = [&](const char* key, const char* y, const char* okey, auto get) {
    auto& c = st.curves[key] = combine(ok, get, xs, "r / a (bin centre)", y);
    if (c.points.empty()) {
      st.curves.erase(key);
      return;
    }
    c.theory.assign(c.points.size(), offset);
    c.theory_label = "uncorrelated disks at fixed total momentum: -1/(N - 1)";
    obs[okey] = point_observable(c, 0, R, std::string(y) + " of disks within 2.25a");
  };
  add("C_L", "longitudinal velocity correlation <v_i.r v_j.r>/<v_x^2>", "C_L_contact",
      [](const ReplicaResult& r) { return &r.structure.vcorr->longitudinal(); });
  add("C_T", "transverse velocity correlation <v_i.t v_j.t>/<v_x^2>", "C_T_contact",
      [](const ReplicaResult& r) { return &r.structure.vcorr->transverse(); });
  add("C_omega", "spin correlation <w_i w_j>/<w^2>", "C_omega_contact",
      [](const ReplicaResult& r) { return &r.structure.vcorr->spin(); });
}

// observe.autocorrelation: velocity and spin autocorrelation in time.
void add_autocorrelation(Context& c) {
  const std::vector<const ReplicaResult*>& ok = c.ok;
  const std::size_t R = c.R;
  auto& obs = c.obs;
  StructureSummary& st = c.st;
  const MeanLags lags = mean_lags(
      ok, [](const ReplicaResult& r) { return r.structure.acf ? &*r.structure.acf : nullptr; },
      [](const ReplicaResult& r) {
        return r.structure.acf->velocity().n > 0 || r.structure.acf->spin().n > 0;
      });
  if (lags.replicas == 0) return;
  auto& v = st.curves["vacf"] = combine(
      ok, [](const ReplicaResult& r) { return &r.structure.acf->velocity(); }, lags.xs,
      "lag tau (time units; mean over replicas of their lags; tau_free = " +
          std::to_string(lags.tau_free) + ")",
      "velocity autocorrelation <v_i(0).v_i(tau)>/2 (T_tr/M at 0)");
  if (!v.points.empty()) {
    obs["vacf_0"] = point_observable(v, 0, R, "velocity autocorrelation at lag 0");
    std::vector<double> rates;
    for (const auto* r : ok)
      if (r->structure.acf->velocity().n > 0)
        rates.push_back(
            initial_decay_rate(r->structure.acf->velocity(), r->structure.acf->lags(), 5));
    obs["vacf_decay_rate"] = replica_mean(
        rates,
        "initial decay rate of the velocity autocorrelation: least-squares slope of "
        "-ln(C(tau)/C(0)) over tau <= tau_free/4, per replica at its own lags (Enskog, "
        "elastic: the collision rate; smooth inelastic: (1 + r)/2 of it); mean of replicas, "
        "error from their spread");
  } else {
    st.curves.erase("vacf");
  }
  auto& w = st.curves["spin_acf"] = combine(
      ok, [](const ReplicaResult& r) { return &r.structure.acf->spin(); }, lags.xs, v.x,
      "spin autocorrelation <w_i(0) w_i(tau)>");
  if (!w.points.empty()) {
    std::vector<double> taus;
    for (const auto* r : ok)
      if (r->structure.acf->spin().n > 0) {
        const double t = one_over_e_time(r->structure.acf->spin(), r->structure.acf->lags());
        if (std::isfinite(t)) taus.push_back(t);
      }
    if (!taus.empty())
      obs["spin_decorrelation_time"] = replica_mean(
          taus,
          "time at which the spin autocorrelation falls to 1/e of its value at 0 (linear "
          "interpolation between the replica's own lags), per replica; mean of replicas, "
          "error from their spread");
  } else {
    st.curves.erase("spin_acf");
  }
}

// observe.collisions: the pre-collision normal velocity u_n.
void add_collisions(Context& c) {
  const std::vector<const ReplicaResult*>& ok = c.ok;
  const structure::StructureData& d0 = c.d0;
  const double T_tr = c.T_tr, T_rel = c.T_rel;
  const std::size_t R = c.R;
  auto& obs = c.obs;
  StructureSummary& st = c.st;
  auto& ref = c.st.reference;
  c.put("un_mean",
        estimate(ok, series([](const structure::StructureData& d) { return d.coll->un_mean_; })),
        "mean pre-collision normal relative velocity u_n over the collisions of each interval "
        "between snapshots");
  const auto un2 =
      estimate(ok, series([](const structure::StructureData& d) { return d.coll->un2_mean_; }));
  ref.un_mean_chaos = structure::chaos_un_mean(T_tr);
  obs["un_mean_ratio"] = ratio(obs["un_mean"], *ref.un_mean_chaos, 0.5 * T_rel, R,
                               "un_mean over its molecular-chaos value sqrt(pi T_tr) at the "
                               "measured T_tr (errors in quadrature)");
  obs["un2_ratio"] =
      ratio(make_observable(un2.value, un2.error, un2.replicas, un2.method),
            structure::chaos_un2_mean(T_tr), T_rel, R,
            "mean u_n^2 over its molecular-chaos value 4 T_tr: the normal-dissipation per "
            "collision, (1 - r^2)/4 <u_n^2>, relative to what mean field assumes");
  Curve u;
  u.x = "u_n / sqrt(T_tr) (pre-collision normal relative velocity)";
  u.y = "collision-weighted density of u_n / sqrt(T_tr)";
  u.method = "pooled histogram over replicas; error sqrt(count) (Poisson)";
  const auto& log0 = d0.coll->log();
  std::vector<double> cnt(log0.counts.size(), 0.0);
  double total = 0;
  for (const auto* r : ok) {
    const auto& lg = r->structure.coll->log();
    if (lg.counts.size() != cnt.size() || lg.bin_width != log0.bin_width) continue;
    for (std::size_t k = 0; k < cnt.size(); ++k) cnt[k] += static_cast<double>(lg.counts[k]);
    total += static_cast<double>(lg.n);
  }
  const double sT = std::sqrt(T_tr), w0 = log0.bin_width / sT;
  for (std::size_t k = 0; k < cnt.size() && total > 0; ++k) {
    const double x = (static_cast<double>(k) + 0.5) * w0;
    u.points.push_back({x, cnt[k] / (total * w0), std::sqrt(cnt[k]) / (total * w0)});
    u.theory.push_back(0.5 * x * std::exp(-0.25 * x * x));
  }
  u.theory_label = "molecular chaos at T_tr: x exp(-x^2/4) / 2";
  st.curves["u_n"] = std::move(u);
}

// observe.msd: MSD(t) and the self-diffusion coefficient from the Einstein relation.
void add_msd(Context& c) {
  // The curve at the mean lags (mean_lags); the ratios and D per replica at its own lags.
  const MeanLags lags = mean_lags(
      c.ok, [](const ReplicaResult& r) { return r.structure.msd ? &*r.structure.msd : nullptr; },
      [](const ReplicaResult& r) { return r.structure.msd->curve().n > 0; });
  if (lags.replicas == 0) return;
  const std::vector<double>& xs = lags.xs;
  const double tau = lags.tau_free;
  auto& curve = c.st.curves["msd"] = combine(
      c.ok, [](const ReplicaResult& r) { return &r.structure.msd->curve(); }, xs,
      "lag t (time units; mean over replicas of their lags; tau_free = " + std::to_string(tau) +
          ")",
      "mean squared displacement <|r_i(t) - r_i(0)|^2> (unwrapped, a^2)");
  if (curve.points.empty()) {
    c.st.curves.erase("msd");
    return;
  }
  std::vector<double> ballistic, Ds;
  for (const auto* r : c.ok) {
    const auto& m = *r->structure.msd;
    const auto& b = m.curve();
    if (b.n == 0) continue;
    // Ballistic law at the shortest nonzero lag: MSD = <v^2> t^2 = 2 T_tr t^2 (M = 1, 2D).
    const double t1 = m.lags()[1];
    ballistic.push_back(b.mean(1) / (2.0 * c.T_tr * t1 * t1));
    std::vector<double> mean(b.bins());
    for (std::size_t k = 0; k < b.bins(); ++k) mean[k] = b.mean(k);
    const double D = structure::einstein_D(
        m.lags(), mean, structure::MeanSquaredDisplacement::kFitFrom * m.tau_free(),
        structure::MeanSquaredDisplacement::kFitTo * m.tau_free());
    if (std::isfinite(D)) Ds.push_back(D);
  }
  c.obs["msd_ballistic_ratio"] = replica_mean(
      ballistic,
      "MSD at the shortest lag (tau_free/64) over the ballistic 2 T_tr t^2, per replica (first "
      "order: 1 - t/(3 tau_v), tau_v the velocity relaxation time); mean of replicas, error "
      "from their spread");
  if (Ds.empty()) return;
  auto& D = c.obs["D_self"] = replica_mean(
      Ds,
      "self-diffusion coefficient: least-squares slope of MSD(t) = 4 D t + c over t in [16, 64] "
      "tau_free, per replica; mean of replicas, error from their spread");
  const double D_th =
      structure::self_diffusion_first_order(c.scene.model, c.nu, engine::henderson_g(c.nu), c.T_tr);
  c.st.reference.D_enskog = D_th;
  // First order, the velocity memory exponential with tau_v = D / T_tr (Ornstein-Uhlenbeck):
  // 2 T t^2 at t << tau_v, 4 D (t - tau_v) at t >> tau_v.
  const double tau_v = D_th / c.T_tr;
  for (const auto& p : curve.points)
    curve.theory.push_back(4.0 * D_th * (p.x - tau_v * (1.0 - std::exp(-p.x / tau_v))));
  curve.theory_label =
      "first order: 4 D (t - tau_v (1 - exp(-t/tau_v))), D = D_enskog, tau_v = D / T_tr";
  c.obs["D_self_ratio"] =
      ratio(D, D_th, 0.5 * c.T_rel, c.R,
            "D_self over the first-order Enskog value sqrt(pi T_tr)/(4 nu g_H) / (eta_n + "
            "eta_t/2), eta_n = (1 + r)/2, eta_t = q (1 + r_t)/(2 (1 + q)) (docs/physics.md); "
            "errors in quadrature");
}

// The summary part of each registry observable, in enumerator order (structure/registry.hpp).
constexpr std::array<void (*)(Context&), structure::kObservableCount> kParts = {
    add_pair_structure, add_velocity_correlations, add_autocorrelation, add_collisions, add_msd};

}  // namespace

void add_structure(const Scene& scene, const std::vector<const ReplicaResult*>& ok, Summary& s) {
  if (ok.empty()) return;
  const auto& d0 = ok.front()->structure;
  const structure::ObservableSet on = d0.on();
  if (!on.any()) return;  // nothing (or a trajectory only)
  const bool three = scene.model.dimension == 3;
  const double nu = three ? scene.model.volume_fraction : scene.model.area_fraction;
  const Observable* T = s.find("T_tr");
  const Observable* rate = s.find("collision_rate");
  if (!T || !rate) return;
  const double T_tr = T->value, T_rel = T->error ? *T->error / T_tr : NAN;
  StructureSummary st;
  auto& ref = st.reference;
  if (three) {
    // Spheres: Carnahan-Starling's contact value and the Enskog rate with it.
    ref.g_contact_carnahan_starling = engine::carnahan_starling_g(nu);
    ref.collision_rate_enskog = engine::enskog_rate_3d(nu, engine::carnahan_starling_g(nu), T_tr);
  } else {
    ref.g_contact_henderson = engine::henderson_g(nu);
    ref.S0_henderson = structure::henderson_S0(nu);
    ref.collision_rate_enskog = structure::enskog_rate(nu, engine::henderson_g(nu), T_tr);
  }
  // Rate over the Enskog rate at the measured T_tr with the equilibrium g: the excess to explain.
  s.observables["collision_excess"] =
      ratio(*rate, *ref.collision_rate_enskog, 0.5 * T_rel, ok.size(),
            three ? "collision_rate over the Enskog rate 12/sqrt(pi) phi g_CS sqrt(T_tr) "
                    "(Carnahan-Starling's g, measured T_tr); errors of both in quadrature"
                  : "collision_rate over the Enskog rate 4/sqrt(pi) nu g_H "
                    "sqrt(T_tr) (Henderson's g, measured T_tr); errors of "
                    "both in quadrature");
  Context c{scene,         ok, d0, nu, scene.model.box_length(), T_tr, T_rel, ok.size(), rate,
            s.observables, st};
  for (const auto& o : structure::kObservables)
    if (on.has(o.id)) kParts[static_cast<std::size_t>(o.id)](c);
  s.structure = std::move(st);
}

}  // namespace roughgas::analysis
