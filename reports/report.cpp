#include "reports/report.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <future>
#include <regex>
#include <set>
#include <sstream>
#include <stdexcept>
#include <string_view>
#include <type_traits>
#include <variant>

#include "analysis/goodness_of_fit.hpp"
#include "format/value_error.hpp"
#include "reports/kick_cycle.hpp"
#include "reports/report_parts.hpp"
#include "reports/structure_figures.hpp"
#include "reports/summary_json.hpp"
#include "scene/keys.hpp"
#include "serial/bytes.hpp"

namespace roughgas::reports {

using nlohmann::json;
namespace fs = std::filesystem;

namespace {

// A link to a subfolder's file, as paper.json names the subfolder; a name that is not a plain
// folder name (a folder from elsewhere may say anything) is shown as text, not linked.
std::string folder_link(const std::string& sub, const std::string& file) {
  const bool plain =
      !sub.empty() && sub != "." && sub != ".." && std::all_of(sub.begin(), sub.end(), [](char c) {
        return std::isalnum(static_cast<unsigned char>(c)) || c == '-' || c == '_' || c == '.';
      });
  if (!plain) return md_text(sub);
  return "[" + sub + "](" + sub + file + ")";
}

// "N = 1024, ν = 0.34, ..." from the resolved scene, numbers as summary.json stores them.
std::string scene_line(const Scene& scene) {
  std::ostringstream o;
  const auto put = [&](const char* label, std::string_view key) {
    const KeySpec* k = find_scene_key(key);
    if (!k || !key_present(scene, *k)) return;
    const std::string v = std::visit(
        [](const auto& x) {
          using T = std::decay_t<decltype(x)>;
          if constexpr (std::is_same_v<T, std::string>)
            return x;
          else
            return json(x).dump();
        },
        k->field.get(scene));
    o << (o.tellp() > 0 ? ", " : "") << label << " = " << md_text(v);
  };
  put("dimension", "system.dimension");  // written only for 3D
  put("N", "system.N");
  put("ν", "system.area_fraction");
  put("φ", "system.volume_fraction");
  put("q", "system.q");
  put("r", "collision.r");
  put("r_t", "collision.r_t");
  put("t_c", "collision.tc");
  put("f_dr", "driving.rotational.f_dr");
  put("T_dr", "driving.rotational.T_dr");
  put("equilibrate", "run.equilibrate");
  put("sample", "run.sample");
  put("samples", "run.samples");
  put("bins", "observe.bins");
  return o.str();
}

std::vector<std::string> observable_order(const analysis::Summary& s) {
  std::vector<std::string> keys;
  for (const auto& k : headline_observables())
    if (s.find(k)) keys.push_back(k);
  for (const auto& [k, v] : s.observables)
    if (std::find(keys.begin(), keys.end(), k) == keys.end()) keys.push_back(k);
  return keys;
}

// The anchor of observable `key`'s entry in the Methods section (letters, digits, '-', '_').
std::string method_anchor(const std::string& key) {
  std::string a = "method-";
  for (char c : key) a += std::isalnum(static_cast<unsigned char>(c)) || c == '_' ? c : '-';
  return a;
}

bool has_systematic(const analysis::Summary& s) {
  for (const auto& [k, o] : s.observables)
    if (o.text_with_systematic && !o.text_with_systematic->empty()) return true;
  return false;
}

// Whether any fitted exponent of the summary has a goodness of fit to show.
bool has_goodness_of_fit(const analysis::Summary& s) {
  for (const char* k : {"alpha_omega", "alpha_v"})
    if (s.find(k) && analysis::goodness_of_fit(s, k)) return true;
  return false;
}

// The goodness-of-fit cell of observable `key`: χ²_λ/ndf and p beside a fitted exponent.
std::string goodness_cell(const analysis::Summary& s, const std::string& key) {
  const auto g = analysis::goodness_of_fit(s, key);
  return g ? g->text : "";
}

// One plain sentence per fitted exponent whose model the toys reject; empty when none.
std::string rejected_fits_markdown(const analysis::Summary& s) {
  std::string md;
  for (const char* k : {"alpha_omega", "alpha_v"})
    if (const auto g = analysis::goodness_of_fit(s, k); g && g->rejected && s.find(k))
      md += std::string(k) + ": " + md_inline(g->rejected_sentence) + "\n\n";
  return md;
}

// Compact: observable, value(error), mean field, a one-word method linking to its entry in the
// Methods section below; and, where the summary has fits, the goodness of fit of each fitted
// exponent (an exponent means nothing without it).
Table observables_table(const analysis::Summary& s) {
  const bool gof = has_goodness_of_fit(s);
  // The quantity as a reader knows it (symbol and words), the key summary.json spells, the
  // unit in reduced units (docs/physics.md).
  Table t{{"quantity", "value (error)", "unit", "mean field", "method"}, {}, {0, 4}};
  if (gof) t.header.push_back("goodness of fit");
  for (const auto& k : observable_order(s)) {
    const auto l = observable_label(k);
    const std::string quantity = md_table_cell(l.symbol) +
                                 (l.meaning.empty() ? "" : ", " + md_table_cell(l.meaning)) +
                                 (l.symbol == k ? "" : " " + md_code(k));
    t.rows.push_back(
        {quantity, obs_text_both(s, k), l.unit, theory_text(s, k),
         "[" + md_text(method_word(s.observables.at(k).method)) + "](#" + method_anchor(k) + ")"});
    if (gof) t.rows.back().push_back(goodness_cell(s, k));
  }
  return t;
}

// One sentence where the simulation and the mean field differ by more than three standard
// errors (each such observable with its relative difference), and what mean field leaves out.
// Empty where they agree or there is no theory to compare.
std::string theory_difference_markdown(const analysis::Summary& s) {
  std::vector<std::string> parts;
  for (const auto& k : headline_observables()) {
    const auto v = obs_value(s, k), e = obs_error(s, k);
    const auto t = theory_number(s.theory, k);
    if (!v || !e || !t || *t == 0 || std::abs(*v - *t) <= 3 * *e) continue;
    const double rel = 100 * (*v - *t) / *t;
    parts.push_back(observable_label(k).symbol + " = " + obs_text(s, k) + " is " +
                    fmt(std::abs(rel), 2) + " % " + (rel > 0 ? "above" : "below") +
                    " the mean field's " + fmt(*t) + " (" + fmt(std::abs(*v - *t) / *e, 2) + " σ)");
  }
  if (parts.empty()) return {};
  std::string list;
  for (std::size_t i = 0; i < parts.size(); ++i)
    list += (i == 0 ? "" : i + 1 == parts.size() ? " and " : ", ") + parts[i];
  return md_inline("Simulation and mean field differ by more than three standard errors: " + list +
                   ". The mean field assumes a homogeneous gas with Maxwellian velocities and "
                   "spins, molecular chaos (colliding pairs uncorrelated) and Henderson's "
                   "equilibrium contact value g(2a) (docs/physics.md); the differences measure "
                   "what those assumptions leave out at this inelasticity and density. With "
                   "observe.structure = true, collision_excess_g and collision_excess_velocity "
                   "split the collision-rate excess into the contact value and the velocities.") +
         "\n\n";
}

// A method text with its numbers in parentheses dropped: observables measured the same way
// share one table note.
std::string method_template(const std::string& m) {
  static const std::regex numbers(R"( ?\([-+0-9.eE]+\))");
  return std::regex_replace(m, numbers, "");
}

// results.tex: the values with one-letter notes; the methods (without their numbers) as notes
// under the table, so it fits a page.
std::string results_tex(const analysis::Summary& s, const std::string& name) {
  const bool gof = has_goodness_of_fit(s);
  Table t{{"observable", "value", "unit", "mean field"}, {}};
  if (gof) t.header.push_back("goodness of fit");
  std::vector<std::string> templates, notes;
  for (const auto& k : observable_order(s)) {
    const std::string m = method_template(s.observables.at(k).method);
    auto it = std::find(templates.begin(), templates.end(), m);
    if (it == templates.end()) it = templates.insert(templates.end(), m);
    const char letter = static_cast<char>('a' + (it - templates.begin()) % 26);
    t.rows.push_back({k + " (" + letter + ")", obs_text_both(s, k), observable_label(k).unit,
                      theory_text(s, k)});
    if (gof) t.rows.back().push_back(goodness_cell(s, k));
  }
  for (std::size_t i = 0; i < templates.size(); ++i)
    notes.push_back(std::string("(") + static_cast<char>('a' + i % 26) + ") " + templates[i] + ".");
  notes.push_back(
      "Values: ensemble mean with one standard error in the last digits (PDG "
      "rounding). Mean field: the paper's theory for this scene.");
  if (has_systematic(s))
    notes.push_back(
        "Fitted exponents: value(statistical)(fit-range systematic); the first "
        "bracket is the statistical error (bootstrap over (replica, time-block) units, "
        "replica-jackknife floor), the second the "
        "spread of the fitted exponent over fit ranges " +
        std::string(analysis::kFitRangeWindows) + ".");
  if (gof)
    notes.push_back(
        "Goodness of fit: chi2_lambda (the Poisson likelihood-ratio chi-square) over ndf of "
        "the generalized-normal fit, and its p-value from toy Monte Carlo.");
  for (const char* k : {"alpha_omega", "alpha_v"})
    if (const auto g = analysis::goodness_of_fit(s, k); g && g->rejected && s.find(k))
      notes.push_back(std::string(k) + ": " + g->rejected_sentence);
  return latex_table(t, "roughgas results: " + name, notes);
}

// α against the fit window in one sentence per quantity: the windows, their α, and which of
// them come within 2σ (the paper's error) of the paper's value.
std::string alpha_range_sentence(const analysis::Summary& s) {
  std::ostringstream md;
  for (const auto& [q, sym, pv] :
       {std::tuple{"omega", "α_ω", 1.92}, std::tuple{"v", "α_v", 1.41}}) {
    const auto it = s.fits.find(q);
    if (it == s.fits.end() || it->second.alpha_vs_range.empty()) continue;
    std::string windows, values, near;
    for (const auto& p : it->second.alpha_vs_range) {
      if (!p.converged) continue;
      windows += (windows.empty() ? "" : ", ") + g_text(p.x_max, 3);
      char v[32];
      std::snprintf(v, sizeof v, "%.3f", p.alpha);
      values += (values.empty() ? "" : ", ") + std::string(v);
      if (std::abs(p.alpha - pv) < 2 * 0.06)
        near += (near.empty() ? "" : ", ") + std::string("|x| ≤ ") + g_text(p.x_max, 3) + "σ";
    }
    const auto& r = it->second.fit.range;
    md << sym << " over |x| ≤ " << windows << "σ: " << values << " (quoted: the fit over |x| ≤ "
       << g_text(std::max(std::abs(r.lo), std::abs(r.hi)), 3) << "σ); within 2σ of the paper's "
       << fmt(pv, 3) << "(6): " << (near.empty() ? "no window" : near) << ". ";
  }
  return md.str();  // numbers and fixed words only: nothing to escape
}

// The Methods section: each observable's method in full, with the anchor the table links to.
std::string methods_markdown(const analysis::Summary& s) {
  std::ostringstream md;
  md << "## Methods\n\n";
  for (const auto& k : observable_order(s)) {
    const auto& o = s.observables.at(k);
    md << "- []{#" << method_anchor(k) << "}**" << md_text(k) << "** ("
       << md_text(method_word(o.method)) << "): " << md_text(o.method);
    if (o.systematic_fit_range)
      md << ". Fit-range systematic (second bracket): " << fmt(*o.systematic_fit_range, 2)
         << ", the spread of the exponent over the fit ranges " << analysis::kFitRangeWindows;
    md << ".\n";
  }
  return md.str() + "\n";
}

std::string steady_sentence(const analysis::Summary& s) {
  return std::string("Steady state: ") +
         (s.steady_state.reached() ? std::string(s.steady_state.text())
                                   : "**" + md_inline(std::string(s.steady_state.text())) + "**") +
         " — " + md_inline(s.steady_state.detail) +
         (s.homogeneity ? "\n\nHomogeneous cooling state: **" + md_inline(s.homogeneity->verdict) +
                              "** — " + md_inline(s.homogeneity->detail)
                        : std::string());
}

std::string steady_cell(const analysis::Summary& s) {
  return s.steady_state.text();
}

// A paper point's verdict, completed: the first failed replica's status where there is no
// estimate, and a note where the steady state was not reached.
std::string point_verdict(std::string verdict, bool estimated, const analysis::Summary& s) {
  if (!estimated && !s.replica_failures.empty())
    verdict = "no estimate: " + s.replica_failures[0].status;
  if (!s.steady_state.reached()) verdict += "; steady state " + std::string(s.steady_state.text());
  return verdict;
}

// The failed replicas, one line each (at most kListed): the status says why (the collapse
// guard, the work limit) and what to change. Empty when none failed.
std::string failures_markdown(const analysis::Summary& s) {
  if (s.replica_failures.empty()) return {};
  constexpr std::size_t kListed = 10;
  const auto& f = s.replica_failures;
  std::ostringstream md;
  md << "**" << f.size() << " of " << s.replicas
     << " replicas failed** and are left out of every estimate:\n\n";
  for (std::size_t i = 0; i < f.size() && i < kListed; ++i)
    md << "- replica " << f[i].replica << ": " << md_text(f[i].status) << "\n";
  if (f.size() > kListed)
    md << "- … and " << f.size() - kListed << " more (`replica_failures` in summary.json)\n";
  return md.str() + "\n";
}

std::string files_note(const std::string& tex, const std::string& manifest) {
  return "The tables above as LaTeX (siunitx `\\num{}`): [" + tex + "](" + tex +
         "). Manifest as JSON: [" + manifest + "](" + manifest + ").\n\n";
}

// A run grown toward run.target: each target beside the error reached, and the cost predicted
// after the first batch beside the cost spent. Empty for a run of fixed size.
std::string target_section(const analysis::Summary& s) {
  if (!s.target) return {};
  const auto& t = *s.target;
  Table tt{{"target", "wanted error", "reached error", "met"}, {}};
  for (const auto& item : t.targets)
    tt.rows.push_back({item.key,
                       item.wanted_text +
                           (item.wanted_text.back() == '%' ? " (" + fmt(item.wanted, 3) + ")" : ""),
                       item.error ? fmt(*item.error, 3) : "not measured by this scene",
                       item.met     ? "yes"
                       : item.error ? "**no**"
                                    : "—"});
  std::string batches;
  for (const int b : t.batches) batches += (batches.empty() ? "" : ", ") + std::to_string(b);
  std::ostringstream md;
  md << "## Target errors (run.target)\n\n"
     << markdown_table(tt) << "\n"
     << "The ensemble grew in batches to " << batches
     << " replicas and stopped: " << md_inline(t.stopped_by) << ".\n\n";
  Table tc{{"", "replicas", "CPU s"}, {}};
  tc.rows.push_back({"predicted after the first batch (error ∝ replicas^−1/2)",
                     std::to_string(t.predicted_replicas), fmt(t.predicted_cpu_s, 3)});
  tc.rows.push_back({"spent", std::to_string(s.replicas), fmt(s.cost.cpu_s, 3)});
  md << markdown_table(tc) << "\n";
  return md.str();
}

// One row of a study's cost table: what a run was asked for and what it spent.
std::vector<std::string> cost_row(const std::string& label, const analysis::Summary& s) {
  const auto* t = s.target ? &*s.target : nullptr;
  return {label,
          std::to_string(s.replicas),
          t ? t->stopped_by : "fixed size",
          t ? std::to_string(t->predicted_replicas) : "—",
          t ? fmt(t->predicted_cpu_s, 3) : "—",
          fmt(s.cost.cpu_s, 3),
          fmt(s.cost.simulate_s, 3) + " / " + fmt(s.cost.analyse_s, 2) + " / " +
              fmt(s.cost.report_s, 2)};
}
Table cost_table() {
  return {{"run", "replicas", "stopped by", "predicted replicas", "predicted CPU s", "CPU s",
           "wall s: simulate / analyse / report"},
          {}};
}

void finish(const std::string& dir, const std::string& md, const std::string& title) {
  write_text_atomic(dir + "/report.md", md);
  write_html(dir, title);
}

std::string source_label(const Scene& scene, const std::string& name) {
  return scene.source_path.empty() ? name : scene.source_path;
}

}  // namespace

// ---- one run --------------------------------------------------------------------------------
void write_run_report(const std::string& dir, const analysis::Summary& s, bool figures) {
  if (figures) probe_tools();
  const std::string name = s.scene.name.empty() ? dir : s.scene.name;
  std::ostringstream md;
  md << "# roughgas report: " << md_text(name) << "\n\n";
  // The values first.
  const Table t = observables_table(s);
  md << markdown_table(t) << "\n"
     << "Ensemble means with one standard error in the last digits (PDG rounding), from "
     << s.replicas << " replicas";
  if (has_systematic(s))
    md << "; fitted exponents as value(statistical)(fit-range systematic): the first bracket "
          "is the statistical error (bootstrap over (replica, time-block) units, replica-jackknife "
          "floor), the second the spread over fit ranges "
       << analysis::kFitRangeWindows;
  md << ". Mean field: the paper's theory for this scene";
  if (!s.theory.note.empty()) md << " (" << md_inline(s.theory.note) << ")";
  md << ". Methods: [below](#methods).";
  if (has_goodness_of_fit(s))
    md << " Goodness of fit: χ²_λ (the Poisson likelihood-ratio χ²) over ndf of the "
          "generalized-normal fit each exponent comes from, and its p-value from toy Monte Carlo.";
  md << " Units: reduced, a = M = 1, energies in T0, times in 1/ω0 (docs/physics.md).";
  md << "\n\n"
     << theory_difference_markdown(s) << rejected_fits_markdown(s) << "Scene "
     << md_code(source_label(s.scene, name)) << ": " << scene_line(s.scene)
     << ". Replicas: " << s.replicas << ", seed " << s.seed << ".\n\n"
     << steady_sentence(s) << "\n\n"
     << target_section(s);
  md << failures_markdown(s);
  write_text_atomic(dir + "/results.tex", results_tex(s, name));
  if (!figures) {
    md << "Figures, report.html and the methods: `roughgas report " << md_text(dir)
       << "` (left out here: the report of the study this run belongs to shows its figures).\n";
    const json m = build_manifest(std::span(&s, 1), source_label(s.scene, name));
    write_text_atomic(dir + "/manifest.json", m.dump(2) + "\n");
    write_text_atomic(dir + "/report.md", md.str());
    return;
  }

  md << "## Figures\n\n";
  // The two figures are drawn at once (two gnuplot processes: the report's largest cost).
  auto fig1 = std::async(std::launch::async, [&] {
    return snapshot_figure(dir, dir, "fig1",
                           "Fig. 1: final configuration of replica 0, coloured by spin ω_z");
  });
  auto fig3 = std::async(std::launch::async, [&] {
    return distributions_figure(
        dir, s, dir + "/histograms.csv", "fig3",
        "Fig. 3: distributions of ω and v (scaled by each snapshot's σ), log scale, with the "
        "fitted generalized normal, the paper's exponents and the Gaussian (Maxwellian)");
  });
  const auto f1 = fig1.get();
  const auto f3 = fig3.get();
  if (const auto& f = f1) {
    md << figure_markdown(*f);
    if (fs::exists(dir + "/snapshot.xyz"))
      md << "The same configuration as extended XYZ (opens in OVITO): "
            "[snapshot.xyz](snapshot.xyz).\n\n";
  }
  if (const auto& f = f3) {
    md << figure_markdown(*f);
    md << "Fitted exponents: α_ω = " << md_inline(obs_text_both(s, "alpha_omega"))
       << ", α_v = " << md_inline(obs_text_both(s, "alpha_v")) << " (paper: 1.92(6) and 1.41(6)).";
    for (const char* k : {"alpha_omega", "alpha_v"})
      if (const auto g = analysis::goodness_of_fit(s, k); g && s.find(k))
        md << " " << (std::string(k) == "alpha_v" ? "α_v" : "α_ω") << ": " << md_inline(g->text)
           << ".";
    md << "\n\n";
    if (const auto f = alpha_range_figure(
            dir, s, "fig_alpha_range",
            "α against the fit window |x| ≤ x_max, from the core out to the full range (error "
            "bars: the likelihood Hessian's, too small), with the quoted α (its bootstrap "
            "error), the α of the kurtosis and the paper's value (band)")) {
      md << figure_markdown(*f);
      md << alpha_range_sentence(s) << "\n\n";
    }
  }
  md << structure_section(dir, s);   // [observe] structure and dynamics, when asked
  md << kick_cycle_section(dir, s);  // driven with f_dr below a few collision rates
  md << methods_markdown(s);
  md << "## Files\n\n" << files_note("results.tex", "manifest.json");
  const json m = build_manifest(std::span(&s, 1), source_label(s.scene, name));
  write_text_atomic(dir + "/manifest.json", m.dump(2) + "\n");
  md << "## Manifest\n\n" << manifest_markdown(m, "methods");
  finish(dir, md.str(), "roughgas: " + name);
}

namespace {

// ---- a sweep --------------------------------------------------------------------------------
// A link to a sweep point's report ("[r=0.1](r=0.1/report.html)"); a name that is not a plain
// folder name (a sweep.json from elsewhere may say anything) is shown as text, not linked.
std::string point_link(const std::string& dir, const std::string& sub) {
  const bool plain =
      !sub.empty() && sub != "." && sub != ".." && std::all_of(sub.begin(), sub.end(), [](char c) {
        return std::isalnum(static_cast<unsigned char>(c)) ||
               std::string_view("-_.+=,").find(c) != std::string_view::npos;
      });
  if (!plain) return md_table_cell(sub);
  std::error_code ec;
  const char* file =
      fs::exists(dir + "/" + sub + "/report.html", ec) ? "/report.html" : "/report.md";
  return "[" + sub + "](" + sub + file + ")";
}

// links_in: the sweep's folder, whose point folders the directory column links to (Markdown);
// empty: plain names (LaTeX).
Table sweep_table(const analysis::Sweep& sw, const std::string& links_in = {}) {
  // Beside each fitted exponent its goodness of fit, where any point has one.
  const auto fitted = [](const std::string& k) { return k == "alpha_omega" || k == "alpha_v"; };
  bool gof = false;
  for (const auto& p : sw.points) gof = gof || has_goodness_of_fit(p.summary);
  Table t{{"point"}, {}};
  for (const auto& k : headline_observables()) {
    t.header.push_back(column_label(k));
    if (gof && fitted(k)) t.header.push_back(observable_label(k).symbol + ": χ²_λ/ndf, p");
  }
  t.header.insert(t.header.end(), {"R (mean field)", "steady state", "directory"});
  if (!links_in.empty()) t.markdown_columns = {t.header.size() - 1};
  for (const auto& p : sw.points) {
    std::string label;
    for (const auto& [k, v] : point_values(p)) label += (label.empty() ? "" : ", ") + k + " = " + v;
    std::vector<std::string> row{label};
    for (const auto& k : headline_observables()) {
      row.push_back(obs_text(p.summary, k));
      if (gof && fitted(k)) {
        const auto g = p.summary.find(k) ? analysis::goodness_of_fit(p.summary, k) : std::nullopt;
        row.push_back(g ? fmt(g->chi2_lambda / g->ndf, 3) + ", " + g->p_text : "—");
      }
    }
    row.push_back(theory_text(p.summary, "R"));
    row.push_back(steady_cell(p.summary));
    row.push_back(links_in.empty() ? p.directory : point_link(links_in, p.directory));
    t.rows.push_back(row);
  }
  return t;
}

// The summaries of a sweep's points, appended to `out`.
void add_summaries(const analysis::Sweep& sw, std::vector<analysis::Summary>& out) {
  for (const auto& p : sw.points) out.push_back(p.summary);
}

void sweep_report(const std::string& dir, const analysis::Sweep& sw) {
  probe_tools();
  std::ostringstream md;
  md << "# roughgas sweep report: " << md_text(sw.scene_path) << "\n\n";
  md << "Varied: ";
  for (const auto& a : sw.vary) md << md_code(json(a).dump()) << " ";
  md << "(" << sw.points.size() << " points; each point's own report is in its directory)."
     << "\n\n## Results\n\n";
  const Table t = sweep_table(sw);
  md << markdown_table(sweep_table(sw, dir)) << "\n"
     << md_inline(
            "Units: T0 for temperatures, ω0 for ω_c (reduced units, docs/physics.md); α "
            "as value(statistical)(fit-range systematic). Each directory links to its "
            "point's report.")
     << "\n\n";
  std::ostringstream failed;
  for (const auto& p : sw.points)
    if (!p.summary.replica_failures.empty())
      failed << "- " << md_text(p.directory) << ": " << p.summary.replica_failures.size() << " of "
             << p.summary.replicas << " replicas failed; the first: "
             << md_text(p.summary.replica_failures.front().status) << "\n";
  if (!failed.str().empty()) md << failed.str() << "\n";
  std::ostringstream rejected;
  for (const auto& p : sw.points)
    for (const char* k : {"alpha_omega", "alpha_v"})
      if (const auto g = p.summary.find(k) ? analysis::goodness_of_fit(p.summary, k) : std::nullopt;
          g && g->rejected)
        rejected << "- " << md_text(p.directory) << " (" << k
                 << "): " << md_inline(g->rejected_sentence) << "\n";
  if (!rejected.str().empty())
    md << md_inline(
              "χ²_λ/ndf and p: the goodness of fit of the generalized normal each exponent comes "
              "from (p from toy Monte Carlo). Where p < 0.01:")
       << "\n\n"
       << rejected.str() << "\n";
  write_text_atomic(dir + "/sweep.tex", latex_table(t, "roughgas sweep of " + sw.scene_path));
  if (const auto f = sweep_figure(dir, sw, "fig_sweep")) md << figure_markdown(*f);
  const auto c = fdr_check(sw);
  if (!c.key.empty()) {
    md << "## Driving-frequency check\n\n";
    if (const auto f = fdr_figure(dir, sw, "fig_fdr")) md << figure_markdown(*f);
    md << c.conclusion << "\n\n";
  }
  md << "## Files\n\n"
     << "One row per point: [sweep.csv](sweep.csv), [sweep.json](sweep.json). "
     << files_note("sweep.tex", "manifest.json");
  std::vector<analysis::Summary> summaries;
  add_summaries(sw, summaries);
  const json m = build_manifest(summaries, sw.scene_path);
  write_text_atomic(dir + "/manifest.json", m.dump(2) + "\n");
  md << "## Manifest\n\n" << manifest_markdown(m);
  finish(dir, md.str(), "roughgas sweep: " + sw.scene_path);
}

// ---- accuracy against cost ------------------------------------------------------------------
std::string cost_section(const std::string& dir, const analysis::CostStudy& c,
                         const std::vector<analysis::Summary>& levels, const std::string& prefix) {
  std::ostringstream md;
  const std::vector<std::string> keys = {"T_rot", "R", "alpha_omega", "alpha_v"};
  md << "### Statistical error against budget\n\nEach level doubles the replicas or the sampled "
        "span (alternately; the span where the replicas cannot halve), so the sampled collisions "
        "double from level to level. CPU seconds are the simulation's, summed over replicas";
  if (c.levels.size() >= 2) {
    // What was measured: the equilibration (the same span at every level) and the start-up
    // are not halved, so the CPU time need not double with the sampled collisions.
    const auto& a = c.levels.front();
    const auto& b = c.levels.back();
    const double sampled = (b.replicas * b.sample) / (a.replicas * a.sample);
    md << "; from the smallest budget to the largest the sampled collisions grew × "
       << fmt(sampled, 3) << " and the CPU seconds × "
       << (a.cpu_s > 0 ? fmt(b.cpu_s / a.cpu_s, 2) : std::string("—")) << " (" << a.cpu_s_text
       << " to " << b.cpu_s_text
       << " s): the equilibration, the same at every level, is not part of the budget";
  }
  md << ".\n\n";
  Table t{{"level", "replicas", "sample", "CPU s", "wall s"}, {}};
  for (const auto& k : keys) t.header.push_back(column_label(k));
  for (std::size_t i = 0; i < levels.size(); ++i) {
    const auto& l = c.levels[i];
    std::vector<std::string> row{std::to_string(l.level), std::to_string(l.replicas),
                                 json(l.sample).dump(), l.cpu_s_text, l.wall_s_text};
    for (const auto& k : keys) row.push_back(obs_text(levels[i], k));
    t.rows.push_back(row);
  }
  md << markdown_table(t) << "\n";
  Table e{{"observable", "error at smallest budget", "error at largest budget",
           "fitted exponent b (error ∝ cost^b; expected −0.5)", "predicted CPU s to reach target"},
          {}};
  for (const auto& k : keys) {
    const auto it = c.scaling.find(k);
    if (it == c.scaling.end()) continue;
    const auto& s = it->second;
    e.rows.push_back(
        {k, s.first_error_text, s.last_error_text, s.exponent_text, s.target_text.value_or("—")});
  }
  md << markdown_table(e) << "\n";
  if (const auto f = cost_figure(dir, c, levels, prefix + "fig_cost")) md << figure_markdown(*f);
  if (!c.knobs.empty()) {
    md << "### Systematic knobs: change of the estimate and its cost\n\n" << c.knob_note << "\n\n";
    Table k{{"knob", "setting", "CPU s (× baseline)"}, {}};
    for (const auto& o : keys) k.header.push_back("Δ" + o + " (σ)");
    for (const auto& row : c.knobs) {
      std::vector<std::string> r{row.knob, row.setting, row.cost_text};
      for (const auto& o : keys) {
        const auto it = row.changes.find(o);
        r.push_back(it == row.changes.end() ? "—" : it->second);
      }
      k.rows.push_back(r);
    }
    md << markdown_table(k) << "\n";
    write_text_atomic(dir + "/" + prefix + "knobs.tex", latex_table(k, "systematic knobs"));
    md << c.advice << "\n\n";
  }
  write_text_atomic(dir + "/" + prefix + "cost.tex", latex_table(t, "error against budget"));
  return md.str();
}

// Each level carries the numbers of its summary (not its scene).
std::vector<analysis::Summary> cost_levels(const analysis::CostStudy& c) {
  std::vector<analysis::Summary> levels;
  for (const auto& l : c.levels) {
    analysis::Summary s;
    s.version = l.version;
    s.replicas = l.replicas;
    s.seed = l.seed;
    s.cost = l.cost;
    s.observables = l.observables;
    levels.push_back(std::move(s));
  }
  return levels;
}

void cost_report(const std::string& dir, const analysis::CostStudy& c) {
  const auto levels = cost_levels(c);
  std::ostringstream md;
  md << "# roughgas cost report: " << md_text(c.scene) << "\n\n"
     << md_text(c.description) << "\n\n"
     << cost_section(dir, c, levels, "")
     << "## Files\n\n[cost.json](cost.json), [cost.csv](cost.csv); "
     << files_note("cost.tex", "manifest.json");
  const json m = build_manifest(levels, c.scene, {{"analysis", c.analysis}});
  write_text_atomic(dir + "/manifest.json", m.dump(2) + "\n");
  md << "## Manifest\n\n" << manifest_markdown(m);
  finish(dir, md.str(), "roughgas cost: " + c.scene);
}

// ---- the paper ------------------------------------------------------------------------------
struct Deviation {
  std::string text;  // "+3.1(1.2) %"
  double z = 0;      // in standard errors
  double rel = 0;    // relative deviation
};
std::optional<Deviation> deviation(const analysis::Summary& s, const std::string& key,
                                   double theory) {
  const auto* o = s.find(key);
  if (!o || !o->error) return {};
  const double v = o->value;
  const double e = *o->error;
  Deviation d;
  d.rel = v / theory - 1;
  d.z = e > 0 ? (v - theory) / e : 0;
  d.text = derived_text(100 * d.rel, 100 * e / theory, s.replicas) + " %";
  return d;
}

std::string sigma_text(double z) {
  return (std::abs(z) >= 10 ? fmt(std::round(std::abs(z)), 6) : fmt(std::abs(z), 2)) + " σ";
}

// A point against mean field: the deviation (empty where it agrees within errors) and the
// judgement. A table cell shows the judgement alone (the cells beside it hold the deviation);
// the list of differences the whole sentence.
struct Verdict {
  std::string by, sep, judgement;
  std::string sentence() const { return by + sep + judgement; }
};

// Where the paper claims agreement it also says the worst deviation (r = 1e-4) is "of the
// order of only 10 %": up to 15 % counts as that order; beyond it the result differs.
Verdict verdict(const std::optional<Deviation>& d, bool paper_agrees) {
  if (!d || std::isnan(d->z)) return {"", "", "no estimate"};
  const std::string by = "deviates from mean field by " + d->text + " (" + sigma_text(d->z) + ")";
  if (std::abs(d->z) < 2) {
    return {"", "",
            paper_agrees ? "agrees with mean field within errors, as in the paper"
                         : "agrees with mean field within errors; the paper shows strong "
                           "deviations here: **differs from the paper**"};
  }
  if (std::abs(d->rel) <= 0.10)
    return paper_agrees ? Verdict{by, ": ", "within 10 %, as the paper's \"very good agreement\""}
                        : Verdict{by, "; ",
                                  "the paper shows strong deviations here: **differs from the "
                                  "paper**"};
  if (std::abs(d->rel) <= 0.15 && paper_agrees)
    return {by, ": ",
            "of the order of the paper's \"only 10 %\" at its lowest r, but larger than its "
            "\"very good agreement\" elsewhere"};
  return paper_agrees ? Verdict{by, ": ", "more than the paper's ≈10 %: **differs from the paper**"}
                      : Verdict{by, ", ", "as the paper (strong deviations)"};
}

std::string point_text(const analysis::SweepPoint& p, const std::string& key) {
  const auto* v = point_value(p, key);
  return v ? *v : "?";
}

// A result file read and typed by `from`; any failure is a MalformedResult naming the file.
template <class F>
auto read_result(const std::string& path, F from) {
  const json j = read_json(path);
  try {
    return from(j);
  } catch (const std::exception& e) {
    throw MalformedResult(path + " is not a roughgas result (" +
                          std::string(e.what()).substr(0, 120) + ")");
  }
}

// DIR/summary.json or DIR/sweep.json, typed.
analysis::Summary read_summary(const std::string& dir) {
  return read_result(dir + "/summary.json", [](const json& j) { return summary_from_json(j); });
}
analysis::Sweep read_sweep(const std::string& dir) {
  return read_result(dir + "/sweep.json", [](const json& j) { return sweep_from_json(j); });
}

void paper_report(const std::string& dir, const analysis::PaperRecord& pj) {
  probe_tools();
  const auto part = [&](const std::string& k) -> std::string {
    const auto it = pj.parts.find(k);
    return it == pj.parts.end() ? "" : dir + "/" + it->second;
  };
  std::vector<analysis::Summary> summaries;
  std::ostringstream md, differs;
  Table costs = cost_table();
  md << "# roughgas: rotationally driven rough spheres, the paper reproduced (" << pj.mode
     << " mode)\n\n"
     << pj.description << "\n\n";
  std::string tex;

  // Figs. 1 and 3 share one run (N, ν = 0.34, r = 0.1, r_t = 1).
  std::optional<analysis::Summary> s13;
  if (const auto d = part("fig1_fig3"); !d.empty() && fs::exists(d + "/summary.json")) {
    s13 = read_summary(d);
    summaries.push_back(*s13);
    costs.rows.push_back(cost_row("Figs. 1, 3", *s13));
    md << "## Fig. 1: snapshot\n\n"
       << scene_line(s13->scene) << ". " << steady_sentence(*s13) << "\n\n";
    if (const auto f = snapshot_figure(dir, d, "fig1",
                                       "Fig. 1: steady-state configuration (replica 0), "
                                       "coloured by spin ω_z"))
      md << figure_markdown(*f);
    const std::string rel = pj.parts.at("fig1_fig3");
    if (fs::exists(d + "/snapshot.xyz"))
      md << "Extended XYZ for OVITO: [" << rel << "/snapshot.xyz](" << rel << "/snapshot.xyz); ";
    md << "the run's own report: [" << rel << "/report.md](" << rel << "/report.md).\n\n";
  }

  // Fig. 2: against r.
  Table t2{{"r", "T_rot (T0)", "T_rot/T_rot^MF(0)", "MF", "T_rot − MF", "R", "R (MF)", "R − MF",
            "f_TC", "verdict"},
           {}};
  if (const auto d = part("fig2"); !d.empty() && fs::exists(d + "/sweep.json")) {
    const auto sw2 = read_sweep(d);
    add_summaries(sw2, summaries);
    for (const auto& point : sw2.points)
      costs.rows.push_back(
          cost_row("Fig. 2, r = " + point_text(point, "collision.r"), point.summary));
    md << "## Fig. 2: T_rot and R against r (r_t = 1)\n\n";
    if (const auto f = paper_fig2(dir, sw2, "fig2")) md << figure_markdown(*f);
    const auto mf0 =
        sw2.points.empty() ? std::nullopt : mean_field_steady(sw2.points[0].summary.scene, 0.0);
    for (const auto& point : sw2.points) {
      const auto& p = point.summary;
      const auto mf = mean_field_steady(p.scene);
      std::string ratio = "—";
      if (const auto* T = p.find("T_rot"); mf0 && T && T->error)
        ratio = derived_text(T->value / mf0->T_rot, *T->error / mf0->T_rot, p.replicas);
      const auto dR = mf ? deviation(p, "R", mf->R) : std::nullopt;
      const auto dT = mf ? deviation(p, "T_rot", mf->T_rot) : std::nullopt;
      // The worse of the two sets the verdict.
      const bool t_worse = dT && (!dR || std::abs(dT->z) > std::abs(dR->z));
      const Verdict vd = verdict(t_worse ? dT : dR, true);
      const std::string who = t_worse ? "T_rot " : "";
      const std::string v = point_verdict(who + vd.sentence(), dR || dT, p);
      t2.rows.push_back({point_text(point, "collision.r"), obs_text(p, "T_rot"), ratio,
                         mf && mf0 ? fmt(mf->T_rot / mf0->T_rot) : "—", dT ? dT->text : "—",
                         obs_text(p, "R"), mf ? fmt(mf->R) : "—", dR ? dR->text : "—",
                         obs_text(p, "tc_fraction"),
                         point_verdict(who + vd.judgement, dR || dT, p)});
      if (v.find("differs") != std::string::npos || v.find("larger than") != std::string::npos)
        differs << "- Fig. 2, r = " << point_text(point, "collision.r") << ": " << v << ".\n";
    }
    md << "The paper: \"the agreement with the MF prediction is very good, even for the lowest "
          "value r = 10^−4 … the deviation from MF theory is of the order of only 10 %\".\n\n"
       << markdown_table(t2) << "\n";
    tex += latex_table(t2, "Fig. 2: against r") + "\n";
    if (pj.fig2_note) md << *pj.fig2_note << "\n\n";
  }

  // Fig. 3: distributions and alpha.
  Table t3{{"quantity", "fit window", "simulation", "goodness of fit", "paper", "difference (σ)",
            "verdict"},
           {}};
  if (s13) {
    md << "## Fig. 3: distributions of ω and v (r = 0.1, r_t = 1)\n\n";
    const std::string d = part("fig1_fig3");
    if (const auto f = distributions_figure(
            dir, *s13, d + "/histograms.csv", "fig3",
            "Fig. 3: distributions of ω (a) and v (b) on a log scale with the fitted generalized "
            "normal (dashed) and the Gaussian/Maxwellian"))
      md << figure_markdown(*f);
    if (const auto f = alpha_range_figure(
            dir, *s13, "fig3_alpha_range",
            "α against the fit window |x| ≤ x_max (likelihood fit; error bars the Hessian's), with "
            "the quoted α, the α of the kurtosis and the paper's value (band)")) {
      md << figure_markdown(*f) << alpha_range_sentence(*s13) << "\n\n";
    }
    const auto window_of = [&](const std::string& k) -> std::string {
      const std::string q = k.find("omega") != std::string::npos ? "omega" : "v";
      const auto it = s13->fits.find(q);
      if (it == s13->fits.end()) return "—";
      const auto& r = it->second.fit.range;
      return "|x| ≤ " + g_text(std::max(std::abs(r.lo), std::abs(r.hi)), 3) + "σ";
    };
    const auto gof_of = [&](const std::string& k) -> std::string {
      const auto g = analysis::goodness_of_fit(*s13, k);
      return g ? g->text : "—";
    };
    const std::vector<std::tuple<std::string, std::string, double>> rows = {
        {"alpha_omega", "1.92(6)", 1.92},
        {"alpha_omega_paper_fit", "1.92(6)", 1.92},
        {"alpha_v", "1.41(6)", 1.41},
        {"alpha_v_paper_fit", "1.41(6)", 1.41}};
    for (const auto& [k, paper, pv] : rows) {
      const auto* o = s13->find(k);
      if (!o) continue;
      std::string diff = "—", v = "no error";
      if (o->error) {
        // The fit-range systematic is part of what the simulation's α can be: include it.
        const double sys = o->systematic_fit_range.value_or(0.0);
        const double z =
            (o->value - pv) / std::sqrt(*o->error * *o->error + sys * sys + 0.06 * 0.06);
        diff = fmt(z, 2);
        v = std::abs(z) < 2 ? "agrees with the paper within errors" : "**differs from the paper**";
        if (std::abs(z) >= 2)
          differs << "- Fig. 3, " << k << " = "
                  << md_inline(o->text_with_systematic.value_or(o->text)) << " against the paper's "
                  << paper << " (" << diff << " σ combined).\n";
      }
      const bool own = k == "alpha_omega" || k == "alpha_v";
      t3.rows.push_back({k, window_of(k), o->text_with_systematic.value_or(o->text),
                         own ? gof_of(k) : "least squares (biased)", paper, diff, v});
    }
    // The core window, from the fit-range scan (error: the likelihood Hessian's).
    for (const auto& [q, pv] : {std::pair{"omega", 1.92}, std::pair{"v", 1.41}}) {
      const auto it = s13->fits.find(q);
      if (it == s13->fits.end()) continue;
      for (const auto& p : it->second.alpha_vs_range) {
        if (!p.converged || p.x_max != it->second.alpha_vs_range.front().x_max) continue;
        const double z = (p.alpha - pv) / std::sqrt(p.alpha_error * p.alpha_error + 0.06 * 0.06);
        t3.rows.push_back({std::string("alpha_") + q + " (core)",
                           "|x| ≤ " + g_text(p.x_max, 3) + "σ",
                           format::pdg_text(p.alpha, p.alpha_error, 2) + " (Hessian)", "—",
                           pv == 1.92 ? "1.92(6)" : "1.41(6)", fmt(z, 2),
                           std::abs(z) < 2 ? "agrees with the paper within errors"
                                           : "**differs from the paper**"});
      }
    }
    for (const char* k : {"kurtosis_omega", "kurtosis_v"})
      if (s13->find(k))
        t3.rows.push_back({k, "all", obs_text(*s13, k), "—",
                           std::string(k) == "kurtosis_omega" ? "3.085" : "3.990", "—",
                           "kurtosis the paper's α implies (Gaussian: 3)"});
    md << "alpha_* is the Poisson-likelihood fit (first bracket: statistical, a bootstrap over "
          "(replica, time-block) units with a replica-jackknife floor; second: the fit-range "
          "systematic); alpha_*_paper_fit is the paper's least-squares fit with A, B, α free "
          "(biased, docs/statistics.md). The difference is (simulation − paper)/√(σ_stat² + "
          "σ_sys² + 0.06²). The goodness of fit is that of the likelihood fit (χ²_λ over ndf, "
          "p from toy Monte Carlo); the core row is the fit over the innermost window of the "
          "fit-range scan (error: the likelihood Hessian's, too small for correlated samples; "
          "difference against the paper's 0.06 alone).\n\n"
       << markdown_table(t3) << "\n";
    tex += latex_table(t3, "Fig. 3: exponents") + "\n";
  }

  // Fig. 4: against r_t.
  Table t4{{"r_t", "R", "R (MF)", "R − MF", "f_TC", "verdict"}, {}};
  if (const auto d = part("fig4"); !d.empty() && fs::exists(d + "/sweep.json")) {
    const auto sw4 = read_sweep(d);
    add_summaries(sw4, summaries);
    for (const auto& point : sw4.points)
      costs.rows.push_back(
          cost_row("Fig. 4, r_t = " + point_text(point, "collision.r_t"), point.summary));
    md << "## Fig. 4: R against r_t (r = 0.1)\n\n";
    if (const auto f = paper_fig4(dir, sw4, "fig4")) md << figure_markdown(*f);
    for (const auto& ns : pj.not_simulated)
      t4.rows.push_back({std::to_string(ns.r_t), "not simulated", "∞ (none)", "—", "—", ns.reason});
    for (const auto& point : sw4.points) {
      const auto& p = point.summary;
      const auto mf = mean_field_steady(p.scene);
      const auto dR = mf ? deviation(p, "R", mf->R) : std::nullopt;
      const Verdict vd = verdict(dR, p.scene.model.r_t > 0);
      const std::string v = point_verdict(vd.sentence(), dR.has_value(), p);
      t4.rows.push_back({point_text(point, "collision.r_t"), obs_text(p, "R"),
                         mf ? fmt(mf->R) : "—", dR ? dR->text : "—", obs_text(p, "tc_fraction"),
                         point_verdict(vd.judgement, dR.has_value(), p)});
      if (v.find("differs") != std::string::npos)
        differs << "- Fig. 4, r_t = " << point_text(point, "collision.r_t") << ": " << v << ".\n";
    }
    md << "The paper: \"for positive r_t there is still good agreement with MF theory, strong "
          "deviations appear as r_t → −1\".\n\n"
       << markdown_table(t4) << "\n";
    tex += latex_table(t4, "Fig. 4: against r_t") + "\n";
  }

  // Driving frequency.
  if (const auto d = part("fdr"); !d.empty() && fs::exists(d + "/sweep.json")) {
    const auto sw = read_sweep(d);
    add_summaries(sw, summaries);
    md << "## Driving-frequency check (H_dr = f_dr T_dr fixed)\n\n";
    if (const auto f = fdr_figure(dir, sw, "fig5_fdr")) md << figure_markdown(*f);
    Table tf{{"f_dr (ω0)", "T_dr (T0)", column_label("collision_rate"), column_label("T_tr"),
              column_label("T_rot"), "R", "steady state"},
             {}};
    for (const auto& point : sw.points) {
      std::string fk, tk;
      for (const auto& [k, v] : point_values(point)) {
        if (k.find("f_dr") != std::string::npos) fk = v;
        // T_dr = H_dr / f_dr as the plan computed it (33.333333333333336): 6 digits to read.
        if (k.find("T_dr") != std::string::npos) tk = fmt(std::strtod(v.c_str(), nullptr), 6);
      }
      const auto& p = point.summary;
      costs.rows.push_back(cost_row("f_dr = " + fk, p));
      tf.rows.push_back({fk, tk, obs_text(p, "collision_rate"), obs_text(p, "T_tr"),
                         obs_text(p, "T_rot"), obs_text(p, "R"), steady_cell(p)});
    }
    md << markdown_table(tf) << "\n"
       << fdr_check(sw).conclusion << "\n\n"
       << "The paper: driving frequencies \"lower than, but of the same order as Ω\" give a "
          "similar behaviour, provided a steady state is reached.\n\n";
    tex += latex_table(tf, "driving-frequency check") + "\n";
  }

  // Beyond the paper: structure and dynamics, the r = 0.1 gas beside elastic disks.
  if (const auto a = part("beyond_r01"), b = part("beyond_elastic");
      !a.empty() && !b.empty() && fs::exists(a + "/summary.json") &&
      fs::exists(b + "/summary.json")) {
    const std::vector<analysis::Summary> runs{read_summary(a), read_summary(b)};
    summaries.insert(summaries.end(), runs.begin(), runs.end());
    const std::vector<std::string> labels{"r = 0.1, r_t = 1 (driven)", "elastic smooth"};
    for (std::size_t i = 0; i < runs.size(); ++i)
      costs.rows.push_back(cost_row("beyond: " + labels[i], runs[i]));
    md << "## Beyond the paper: structure and dynamics\n\n"
       << "The paper calls the driven gas \"spatially homogeneous — apart from small density "
          "fluctuations not quantified here\". Here they are quantified: the r = 0.1 point beside "
          "elastic smooth disks at the same ν (equilibrium hard disks), "
       << scene_line(runs[0].scene)
       << ". collision_excess is the collision rate over the "
          "Enskog rate at the measured T_tr; it splits into g_contact / g_Henderson "
          "(collision_excess_g) and the rest, carried by velocity correlations at contact "
          "(collision_excess_velocity); un2_ratio is ⟨u_n²⟩ / 4T_tr, the dissipation per "
          "collision relative to mean field's molecular chaos.\n\n"
       << structure_comparison(dir, "beyond_", runs, labels);
  }

  md << "## Where the simulation and the paper differ\n\n";
  const std::string dl = differs.str();
  md << (dl.empty() ? "Nowhere beyond two combined standard errors (and 10 % from mean field "
                      "where the paper claims agreement).\n"
                    : dl)
     << "\n";
  if (!pj.caveats.empty()) md << md_inline(pj.caveats) << "\n\n";
  md << "## What each run cost\n\n";
  if (pj.targets)
    md << "Each point ran " << pj.first_batch.value_or(0)
       << " replicas, then grew in batches until every target error was met ("
       << md_text(*pj.targets) << ") or " << pj.max_replicas.value_or(0) << " replicas. ";
  md << "The prediction is made after the first batch from error ∝ replicas^−1/2. The runs and "
        "their analyses took "
     << fmt(pj.wall_s, 3) << " s of wall time in all (this report follows).\n\n"
     << markdown_table(costs) << "\n";
  write_text_atomic(dir + "/paper_tables.tex", tex);
  md << "## Files\n\nEach part's own results and report: ";
  for (const auto& [k, v] : pj.parts) md << folder_link(v, "/report.md") << " ";
  md << "\n\n" << files_note("paper_tables.tex", "manifest.json");
  json extra = {{"mode", pj.mode}, {"paper_command_wall_s", pj.wall_s}, {"analysis", pj.analysis}};
  if (pj.full_run_estimate) extra["full_run_estimate"] = *pj.full_run_estimate;
  const json m = build_manifest(summaries, "built-in paper plan (" + pj.mode + ")", extra);
  write_text_atomic(dir + "/manifest.json", m.dump(2) + "\n");
  md << "## Manifest\n\n" << manifest_markdown(m);
  finish(dir, md.str(), "roughgas: the paper reproduced");
}

}  // namespace

std::string sweep_csv(const analysis::Sweep& sweep) {
  std::ostringstream o;
  o << provenance_line(sweep);
  std::vector<std::string> keys;
  std::set<std::string> obs;
  for (const auto& p : sweep.points) {
    for (const auto& [k, v] : point_values(p))
      if (std::find(keys.begin(), keys.end(), k) == keys.end()) keys.push_back(k);
    for (const auto& [k, v] : p.summary.observables) obs.insert(k);
  }
  // A fitted exponent has two errors: its statistical error in k_error and its fit-range
  // systematic in k_systematic, the two brackets of its text.
  std::set<std::string> systematic;
  for (const auto& p : sweep.points)
    for (const auto& [k, v] : p.summary.observables)
      if (v.systematic_fit_range) systematic.insert(k);
  for (const auto& k : keys) o << k << ",";
  for (const auto& k : obs) {
    o << k << "," << k << "_error,";
    if (systematic.count(k)) o << k << "_systematic,";
  }
  o << "steady_state\n";
  for (const auto& p : sweep.points) {
    const auto values = point_values(p);
    for (const auto& k : keys) {
      const auto it = values.find(k);
      o << (it == values.end() ? "" : it->second) << ",";
    }
    for (const auto& k : obs) {
      if (const auto* v = p.summary.find(k)) {
        o << g_text(v->value, 17) << ",";
        if (v->error) o << g_text(*v->error, 17);
        o << ",";
        if (systematic.count(k)) {
          if (v->systematic_fit_range) o << g_text(*v->systematic_fit_range, 17);
          o << ",";
        }
      } else {
        o << (systematic.count(k) ? ",,," : ",,");
      }
    }
    o << steady_cell(p.summary) << "\n";
  }
  return o.str();
}

void write_report(const std::string& dir) {
  // The most specific result in DIR decides the kind of report. Everything is read (and a
  // malformed file refused) before anything is written.
  if (fs::exists(dir + "/paper.json")) {
    const auto pj = read_result(dir + "/paper.json", paper_record_from_json);
    try {
      return paper_report(dir, pj);
    } catch (const json::exception& e) {
      throw MalformedResult(dir + "/paper.json or a part of it is malformed (" +
                            std::string(e.what()).substr(0, 120) + ")");
    }
  }
  if (fs::exists(dir + "/sweep.json")) return sweep_report(dir, read_sweep(dir));
  if (fs::exists(dir + "/cost.json")) {
    return cost_report(dir, read_result(dir + "/cost.json", cost_study_from_json));
  }
  if (fs::exists(dir + "/summary.json")) return write_run_report(dir, read_summary(dir));
  throw std::runtime_error("no summary.json, sweep.json, cost.json or paper.json in " + dir);
}

void write_cost_report(const std::string& dir, const analysis::CostStudy& cost) {
  cost_report(dir, cost);
}

void write_paper_report(const std::string& dir, const analysis::PaperRecord& paper) {
  paper_report(dir, paper);
}

void write_sweep_outputs(const std::string& dir, const analysis::Sweep& sweep) {
  write_text_atomic(dir + "/sweep.csv", sweep_csv(sweep));
  sweep_report(dir, sweep);
  // The sweep's completion marker, after every other file of the folder.
  write_text_atomic(dir + "/sweep.json", to_json(sweep).dump(2) + "\n");
}

}  // namespace roughgas::reports
