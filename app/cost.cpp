#include "app/cost.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <map>
#include <optional>
#include <sstream>

#include "analysis/cost_study.hpp"
#include "analysis/estimates.hpp"
#include "analysis/power_law.hpp"
#include "analysis/target.hpp"
#include "analysis/version.hpp"
#include "app/cli_requests.hpp"
#include "app/commands.hpp"
#include "app/output_dir.hpp"
#include "app/paper.hpp"
#include "app/runner.hpp"
#include "format/value_error.hpp"
#include "reports/report.hpp"
#include "reports/summary_json.hpp"
#include "scene/input_error.hpp"
#include "serial/bytes.hpp"

namespace roughgas::app {

namespace {

const std::vector<std::string> kKeys = {"T_tr", "T_rot", "R", "alpha_omega", "alpha_v"};

std::string g(double x, int digits = 3) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.*g", digits, x);
  return buf;
}

using analysis::CostKnob;
using analysis::CostLevel;
using analysis::CostScaling;
using analysis::Summary;

// The value and standard error of an observable, where it has an error.
std::optional<std::pair<double, double>> value_error(
    const std::map<std::string, analysis::Observable>& obs, const std::string& k) {
  const auto it = obs.find(k);
  if (it == obs.end() || !it->second.error) return {};
  return std::make_pair(it->second.value, *it->second.error);
}

CostLevel level_entry(const Summary& s, int level, int replicas, double sample) {
  CostLevel l;
  l.level = level, l.replicas = replicas, l.sample = sample;
  l.cpu_s = s.cost.cpu_s, l.wall_s = s.cost.wall_s;
  l.cpu_s_text = g(s.cost.cpu_s), l.wall_s_text = g(s.cost.wall_s);
  l.collisions = s.cost.collisions, l.seed = s.seed;
  l.version = s.version;
  l.cost = s.cost;
  for (const auto& k : kKeys)
    if (const auto* o = s.find(k)) l.observables[k] = *o;
  return l;
}

// "Δ(σ)" text of alt − base with the combined error, and the shift in combined errors.
std::string change_text(const Summary& base, const Summary& alt, const std::string& k, int reps,
                        double* z_out) {
  const auto a = value_error(base.observables, k), b = value_error(alt.observables, k);
  if (!a || !b) return "—";
  const double d = b->first - a->first, e = std::hypot(a->second, b->second);
  const double z = e > 0 ? d / e : 0;
  if (z_out) *z_out = z;
  return format::pdg_text(d, e, analysis::error_digits(reps)) + " (" + g(z, 2) + ")";
}

// A number as cost.json stores it (cost.csv repeats the file's numbers).
template <class T>
std::string json_number(T x) {
  return nlohmann::json(x).dump();
}

}  // namespace

std::vector<std::pair<int, double>> cost_budgets(int replicas, double sample) {
  std::vector<std::pair<int, double>> b = {{replicas, sample}};
  for (int i = 1; i < 5; ++i) {
    auto [n, s] = b.front();
    // Odd steps halve the span, even steps the replicas (the smallest budget: R/4 × S/4).
    if (i % 2 == 0 && n / 2 >= 2)
      n /= 2;
    else
      s /= 2;
    b.insert(b.begin(), {n, s});
  }
  return b;
}

int cost_command(const CommandLine& cl_in) {
  // 200 bootstrap resamples give a standard error to ~5 %, unless --set says otherwise.
  CommandLine cl = cl_in;
  if (std::none_of(cl.sets.begin(), cl.sets.end(),
                   [](const std::string& s) { return s.rfind("observe.bootstrap=", 0) == 0; }))
    cl.sets.insert(cl.sets.begin(), "observe.bootstrap=200");
  const Scene scene0 = load_scene(cl);
  for (const auto& t : cl.targets)
    if (std::find(kKeys.begin(), kKeys.end(), t.key) == kKeys.end() && t.key != "collision_rate")
      throw InputError("--target " + t.key +
                       ": expected one of T_tr, T_rot, R, alpha_omega, "
                       "alpha_v, collision_rate");
  const std::string dir = cl.out.empty() ? "runs/cost-" + safe_stem(scene0.name) : cl.out;
  ClaimOptions claim;
  claim.inputs = {cl.scene};
  claim.replace = cl.replace;
  OutputFolder folder = claim_output_folder(dir, cl, claim);
  analysis::AnalysisOptions ao;
  ao.bootstrap_resamples = scene0.observe.bootstrap;
  ao.toys = 0;  // the goodness-of-fit p-value is not priced here
  const auto point = [&](Scene scene, const std::string& pdir) {
    RunRequest req = run_request(cl, std::move(scene));
    req.dir = pdir;
    req.analysis = ao;
    return run_point_into(std::move(req));
  };

  const int R = scene0.run.replicas;
  const double S = scene0.run.sample;
  const std::vector<std::pair<int, double>> budgets = cost_budgets(R, S);
  analysis::CostStudy cost;
  cost.version = ::roughgas::version();
  cost.scene = cl.scene;
  cost.analysis = "bootstrap " + std::to_string(scene0.observe.bootstrap) +
                  " resamples, no goodness-of-fit toys";
  cost.description =
      "Accuracy against time for " + cl.scene + ": " + std::to_string(budgets.size()) +
      " budgets from " + std::to_string(budgets.front().first) + " replicas × " +
      g(budgets.front().second) + " to " + std::to_string(R) + " replicas × " + g(S) +
      " collisions per particle (equilibration " + g(scene0.run.equilibrate) +
      " each). CPU seconds count the simulation only (analysis with " +
      std::to_string(scene0.observe.bootstrap) + " bootstrap resamples comes on top).";
  std::vector<Summary> summaries;
  for (std::size_t i = 0; i < budgets.size(); ++i) {
    const auto [reps, sample] = budgets[i];
    if (!cl.quiet)
      std::fprintf(stderr, "cost: budget %zu/%zu: %d replicas x %g collisions per particle\n",
                   i + 1, budgets.size(), reps, sample);
    const Scene sc =
        load_scene(cl, {"run.replicas=" + std::to_string(reps), "run.sample=" + g(sample, 17)});
    summaries.push_back(point(sc, dir + "/level-" + std::to_string(i)));
    cost.levels.push_back(level_entry(summaries.back(), int(i), reps, sample));
  }

  // error ∝ cost^b: log-log least squares over the budgets (analysis/power_law.hpp).
  for (const auto& k : kKeys) {
    std::vector<double> cpu, err, value;
    for (const auto& l : cost.levels) {
      const auto ve = value_error(l.observables, k);
      if (!ve || !(ve->second > 0)) continue;
      cpu.push_back(l.cpu_s);
      err.push_back(ve->second);
      value.push_back(ve->first);
    }
    if (cpu.size() < 2) continue;
    const auto law = analysis::fit_power_law(cpu, err);
    CostScaling s;
    s.exponent = law.exponent, s.log_prefactor = law.log_prefactor, s.points = law.points;
    if (std::isfinite(law.exponent_error)) s.exponent_error = law.exponent_error;
    s.exponent_text = format::pdg_text(law.exponent, law.exponent_error, 2);
    s.first_error_text = g(err.front());
    s.last_error_text = g(err.back());
    for (const auto& t : cl.targets) {
      if (t.key != k) continue;
      // error ∝ cost^(−1/2) from the largest budget (the fitted b is noisy with 5 points); a
      // relative target is made absolute with that budget's value.
      const double tv = t.absolute(value.back());
      const double cpu_last = cpu.back();
      const double need = analysis::cost_for_error(cpu_last, err.back(), tv);
      s.target = tv;
      s.target_cpu_s = need;
      s.target_text =
          "error " + (t.relative ? g(t.error) + " % of " + g(value.back()) + " = " : "") + g(tv) +
          ": " + g(need) + " CPU s (" + g(need / cpu_last, 2) + " × the largest budget)";
    }
    cost.scaling[k] = s;
  }

  // Systematic knobs, each against the middle budget (same replicas and span).
  const std::size_t mid = 2;
  const Summary& base = summaries[mid];
  const int reps = budgets[mid].first;
  const std::vector<std::string> budget_ov = {"run.replicas=" + std::to_string(reps),
                                              "run.sample=" + g(budgets[mid].second, 17)};
  const double base_cpu = base.cost.cpu_s;
  std::vector<std::pair<std::string, std::vector<std::string>>> knobs;
  knobs.push_back({"N (finite size)", {"system.N=" + std::to_string(scene0.model.N * 2)}});
  knobs.push_back({"t_c (TC model)",
                   {"collision.tc=" + g(scene0.model.tc > 0 ? scene0.model.tc * 10 : 1e-5, 6)}});
  knobs.push_back({"equilibration span", {"run.equilibrate=" + g(scene0.run.equilibrate * 4, 6)}});
  knobs.push_back({"histogram bins", {"observe.bins=" + std::to_string(scene0.observe.bins * 2)}});
  knobs.push_back({"histogram range", {"observe.range=" + g(scene0.observe.range * 0.625, 6)}});
  std::vector<std::string> shifted;
  for (std::size_t i = 0; i < knobs.size(); ++i) {
    const auto& [name, ov] = knobs[i];
    if (!cl.quiet) std::fprintf(stderr, "cost: knob %s (%s)\n", name.c_str(), ov[0].c_str());
    std::vector<std::string> all = budget_ov;
    all.insert(all.end(), ov.begin(), ov.end());
    const Summary alt = point(load_scene(cl, all), dir + "/knob-" + std::to_string(i));
    const double cpu = alt.cost.cpu_s;
    CostKnob row{
        name, ov[0], cpu, g(cpu) + " (× " + g(base_cpu > 0 ? cpu / base_cpu : 0, 2) + ")", {}};
    for (const auto& k : kKeys) {
      double z = 0;
      row.changes[k] = change_text(base, alt, k, reps, &z);
      if (std::abs(z) >= 2) shifted.push_back(name + " shifts " + k + " by " + g(z, 2) + " σ");
    }
    cost.knobs.push_back(row);
  }
  // Analysis-only knobs: from the baseline summary, no extra simulation.
  for (const std::string q : {"omega", "v"}) {
    const std::string k = "alpha_" + q;
    const auto* o = base.find(k);
    if (!o) continue;
    CostKnob row{"fit method (" + q + ")",
                 "least squares, A, B, α free (the paper's)",
                 0.0,
                 "0 (analysis only)",
                 {}};
    const double e = o->error.value_or(0.0);
    if (const auto* p = base.find(k + "_paper_fit")) {
      const double d = p->value - o->value;
      row.changes[k] = format::pdg_text(d, e, analysis::error_digits(reps)) + " (" +
                       g(e > 0 ? d / e : 0, 2) + ")";
      if (e > 0 && std::abs(d / e) >= 2)
        shifted.push_back("the fit method shifts " + k + " by " + g(d / e, 2) + " σ");
    }
    cost.knobs.push_back(row);
    if (o->systematic_fit_range) {
      const double sr = *o->systematic_fit_range;
      cost.knobs.push_back({"fit range (" + q + ")",
                            "|x| ≤ x_max varied (fits.alpha_vs_range)",
                            0.0,
                            "0 (analysis only)",
                            {{k, "spread " + g(sr, 2) + " (" + g(e > 0 ? sr / e : 0, 2) + ")"}}});
      if (e > 0 && sr / e >= 2)
        shifted.push_back("the fit range moves " + k + " by " + g(sr / e, 2) + " σ");
    }
  }
  cost.knob_note =
      "Each knob is one run at the middle budget (" + std::to_string(reps) + " replicas × " +
      g(budgets[mid].second) +
      ") with one setting changed; Δ is the change of the estimate against that budget's "
      "baseline, with its combined standard error, and in brackets in units of that error. "
      "|Δ| ≥ 2σ means the knob's systematic effect is visible at this budget.";
  std::ostringstream advice;
  if (shifted.empty()) {
    advice << "No knob moves an estimate by 2 combined standard errors at this budget: the "
              "statistical error dominates, and more replicas (error ∝ cost^−1/2) are the "
              "cheapest accuracy.";
  } else {
    advice << "Visible systematic effects: ";
    for (std::size_t i = 0; i < shifted.size(); ++i) advice << (i ? "; " : "") << shifted[i];
    advice << ". Beyond these, more replicas buy accuracy at error ∝ cost^−1/2.";
  }
  cost.advice = advice.str();

  std::ostringstream csv;
  csv << "# roughgas " << ::roughgas::version() << "; cost of " << cl.scene
      << "\nlevel,replicas,sample,"
      << "cpu_s,wall_s,collisions";
  for (const auto& k : kKeys) csv << "," << k << "," << k << "_error";
  csv << "\n";
  for (const auto& l : cost.levels) {
    csv << l.level << "," << l.replicas << "," << json_number(l.sample) << ","
        << json_number(l.cpu_s) << "," << json_number(l.wall_s) << "," << l.collisions;
    for (const auto& k : kKeys) {
      const auto ve = value_error(l.observables, k);
      csv << "," << (ve ? g(ve->first, 17) : "") << "," << (ve ? g(ve->second, 17) : "");
    }
    csv << "\n";
  }
  write_text_atomic(dir + "/cost.csv", csv.str());
  throw_if_stopped("the cost study's report (no cost.json written)");
  reports::write_cost_report(dir, cost);
  throw_if_stopped("the cost study's report (no cost.json written)");
  // The completion marker, after every other file of the folder.
  write_text_atomic(dir + "/cost.json", reports::to_json(cost).dump(2) + "\n");
  if (!cl.quiet) {
    for (const auto& k : kKeys) {
      const auto it = cost.scaling.find(k);
      if (it == cost.scaling.end()) continue;
      const CostScaling& s = it->second;
      std::cout << "  " << k << ": error " << s.first_error_text << " -> " << s.last_error_text
                << ", exponent " << s.exponent_text
                << (s.target_text ? ", " + *s.target_text : std::string()) << "\n";
    }
    std::cout << "cost results in " << dir << "/ (cost.json, cost.csv, report.md)\n";
  }
  return kExitOk;
}

}  // namespace roughgas::app
