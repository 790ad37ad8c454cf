#include "analysis/homogeneity.hpp"

#include <cmath>
#include <cstdio>
#include <string>

#include "analysis/estimates.hpp"
#include "format/value_error.hpp"
#include "stats/moments.hpp"
#include "stats/steady_state.hpp"

namespace roughgas::analysis {

namespace {

constexpr int kQuarters = 4;
constexpr double kSigma = 3.0;

struct QuarterValues {
  double t_begin = 0, collisions = 0, R = 0, haff = 0, Sk = 0;
};

// One replica's quarters: samples [q S/4, (q+1) S/4). R from the quarter's summed T_rot and
// T_tr (each interval weighted by its length); the Haff slope by least squares of T_tr^(-1/2)
// at the interval midpoints against time.
std::vector<QuarterValues> quarters_of(const ReplicaResult& r, int N) {
  std::vector<QuarterValues> out;
  const std::size_t S = r.series.size();
  const double c_start = static_cast<double>(r.collisions_total - r.collisions);
  for (int q = 0; q < kQuarters; ++q) {
    const std::size_t a = S * q / kQuarters, b = S * (q + 1) / kQuarters;
    QuarterValues v;
    double tr = 0, rot = 0, st = 0, sy = 0, stt = 0, sty = 0, n = 0;
    for (std::size_t i = a; i < b; ++i) {
      const double t0 = i == 0 ? r.t_begin : r.series[i - 1].t, t1 = r.series[i].t;
      const double dt = t1 - t0;
      tr += r.series[i].T_tr * dt;
      rot += r.series[i].T_rot * dt;
      if (r.series[i].T_tr > 0) {
        const double t = 0.5 * (t0 + t1), y = 1.0 / std::sqrt(r.series[i].T_tr);
        st += t, sy += y, stt += t * t, sty += t * y, n += 1;
      }
    }
    v.t_begin = a == 0 ? r.t_begin : r.series[a - 1].t;
    v.collisions = 2.0 * ((a == 0 ? c_start : r.series[a - 1].collisions) - c_start) / N;
    v.R = tr > 0 ? rot / tr : 0.0;
    if (r.structure.S) {  // one S(k_min) per snapshot, one snapshot per interval
      const auto& k = r.structure.S->kmin_series();
      double sum = 0;
      std::size_t cnt = 0;
      for (std::size_t i = a; i < b && i < k.size(); ++i) sum += k[i], ++cnt;
      v.Sk = cnt ? sum / static_cast<double>(cnt) : 0.0;
    }
    const double den = n * stt - st * st;
    v.haff = n >= 2 && den > 0 ? (n * sty - st * sy) / den : 0.0;
    out.push_back(v);
  }
  return out;
}

}  // namespace

std::optional<Homogeneity> homogeneity_of(const Scene& scene, const Theory& theory,
                                          const std::vector<const ReplicaResult*>& ok) {
  if (theory.driven || theory.equilibrium || ok.empty()) return std::nullopt;
  const auto& m = scene.model;
  const bool rotation = m.has_rotation();
  const bool structure = ok.front()->structure.S.has_value();
  Homogeneity h;
  if (theory.prediction.cooling.exists && theory.prediction.cooling.tau > 0)
    h.haff_slope_theory =
        1.0 / (theory.prediction.cooling.tau * std::sqrt(theory.prediction.cooling.T_tr0));
  std::vector<std::vector<QuarterValues>> per;
  for (const auto* r : ok)
    if (r->series.size() >= 2 * kQuarters) per.push_back(quarters_of(*r, m.N));
  const std::size_t R = per.size();
  const std::string method =
      "per replica over a quarter of the sampled span; mean over replicas, error from their "
      "spread";
  for (int q = 0; q < kQuarters && R > 0; ++q) {
    HomogeneityQuarter out;
    stats::Moments t, c, rr, hs, sk;
    for (const auto& p : per) {
      t.add(p[q].t_begin);
      c.add(p[q].collisions);
      rr.add(p[q].R);
      hs.add(p[q].haff);
      sk.add(p[q].Sk);
    }
    out.t_begin = t.mean();
    out.collisions_per_particle = c.mean();
    const double se_r = R > 1 ? rr.standard_error() : NAN, se_h = R > 1 ? hs.standard_error() : NAN;
    if (rotation) out.R = make_observable(rr.mean(), se_r, R, method);
    out.haff_slope = make_observable(hs.mean(), se_h, R, method);
    if (structure)
      out.S_k_min = make_observable(sk.mean(), R > 1 ? sk.standard_error() : NAN, R, method);
    h.quarters.push_back(std::move(out));
  }
  if (R < 2) {
    h.verdict = "inconclusive";
    h.detail = "fewer than 2 replicas with at least " + std::to_string(2 * kQuarters) +
               " samples: the change between quarters has no error";
    return h;
  }
  const double thr = stats::student_threshold(kSigma, static_cast<double>(R - 1));
  // Paired change from the first quarter, relative to it, over replicas.
  std::string detail;
  int first_bad = -1;
  // Change of `field` from quarter `from` to quarter q, relative to quarter `from`.
  const auto change = [&](double QuarterValues::*field, int from, int q, double* rel,
                          double* rel_se) {
    stats::Moments d;
    double base = 0;
    for (const auto& p : per) d.add(p[q].*field - p[from].*field), base += p[from].*field;
    base /= static_cast<double>(R);
    const double se = d.standard_error();
    if (rel) *rel = base != 0 ? d.mean() / std::abs(base) : d.mean();
    if (rel_se) *rel_se = base != 0 ? se / std::abs(base) : se;
    return !(std::abs(d.mean()) < thr * se);
  };
  const auto test = [&](const char* name, double QuarterValues::*field, int q) {
    double rel = 0, rel_se = 0;
    const bool beyond = change(field, 0, q, &rel, &rel_se);
    if (beyond && (first_bad < 0 || q < first_bad)) first_bad = q;
    char thr_text[16];
    std::snprintf(thr_text, sizeof thr_text, "%.3g", thr);
    detail += (detail.empty() ? "" : "; ") + std::string(name) + " quarter " +
              std::to_string(q + 1) +
              " - quarter 1: " + format::pdg_text(100.0 * rel, 100.0 * rel_se) + "%" +
              (beyond ? " (beyond " : " (within ") + thr_text + " SE)";
  };
  for (int q = 1; q < kQuarters; ++q) {
    if (rotation) test("R", &QuarterValues::R, q);
    test("Haff slope", &QuarterValues::haff, q);
    if (structure) test("S(k_min)", &QuarterValues::Sk, q);
  }
  detail += " (Student-t threshold at " + std::to_string(R - 1) + " dof, two-sided p of " +
            std::to_string(static_cast<int>(kSigma)) + " sigma; " + std::to_string(R) +
            " replicas)";
  // Only the first quarter differs and the later ones agree with each other: the start had not
  // yet relaxed to the HCS (a transient), which is not a departure from it.
  bool later_agree = first_bad == 1;
  for (int q = 2; q < kQuarters && later_agree; ++q) {
    if (rotation && change(&QuarterValues::R, q - 1, q, nullptr, nullptr)) later_agree = false;
    if (change(&QuarterValues::haff, q - 1, q, nullptr, nullptr)) later_agree = false;
    if (structure && change(&QuarterValues::Sk, q - 1, q, nullptr, nullptr)) later_agree = false;
  }
  if (later_agree) {
    h.verdict = "inconclusive";
    h.detail =
        "the first quarter differs from the later ones, which agree with each other: a "
        "transient from the start toward the homogeneous cooling state (discard more with "
        "run.equilibrate), not a departure from it: " +
        detail;
  } else if (first_bad > 0) {
    h.verdict = "inhomogeneous";
    h.since_t = h.quarters[first_bad].t_begin;
    h.since_collisions_per_particle = h.quarters[first_bad].collisions_per_particle;
    char buf[160];
    std::snprintf(buf, sizeof buf,
                  "left the homogeneous cooling state by quarter %d (t = %.4g, %.3g collisions "
                  "per particle into the sampled span): ",
                  first_bad + 1, *h.since_t, *h.since_collisions_per_particle);
    h.detail = buf + detail;
  } else {
    h.verdict = "homogeneous";
    h.detail = std::string(structure ? "R, the Haff slope and S(k_min)" : "R and the Haff slope") +
               " stay constant over the quarters: " + detail;
  }
  return h;
}

}  // namespace roughgas::analysis
