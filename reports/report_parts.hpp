#pragma once
// Pieces of the report shared by report.cpp, figures.cpp, tables.cpp, manifest.cpp and
// run_outputs.cpp. Rule for every writer here: a number shown in report.md is the text of an
// observable (PDG-rounded by the analysis), a number of the summary or scene printed as
// summary.json stores it, or a labelled derived quantity (theory, ratios) computed from those.
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <span>
#include <stdexcept>
#include <string>
#include <vector>

#include "analysis/summary.hpp"
#include "reports/gnuplot.hpp"
#include "reports/report.hpp"

namespace roughgas::reports {

// Throws MalformedResult when the file cannot be read or is not JSON.
nlohmann::json read_json(const std::string& path);

// Text from the user (scene names, paths, --set and --vary values) for report.md: every
// character Markdown or HTML would read as markup is backslash-escaped (so pandoc and the
// built-in converter show it literally: no raw HTML, links or images), control characters
// become spaces.
std::string md_text(const std::string& s);
// The same inside a code span: `s` with a fence longer than any run of backticks in it.
std::string md_code(const std::string& s);
// Undoes md_text's backslash escapes (the built-in HTML converter, which escapes for HTML).
std::string md_unescape(const std::string& s);
// Text for LaTeX: specials escaped, control characters (which would end a % comment) as spaces.
std::string latex_escape(const std::string& s);

struct Table {
  std::vector<std::string> header;
  std::vector<std::vector<std::string>> rows;
};
std::string markdown_table(const Table& t);
// The same table as a LaTeX tabular; value(uncertainty) cells become siunitx \num{...}.
std::string latex_table(const Table& t, const std::string& caption);
// One cell: "1.92(6)" -> "\num{1.92(6)}", "3.2 (error unavailable)" -> "\num{3.2} (error
// unavailable)", anything else escaped as text.
std::string latex_cell(const std::string& text);

// The observables shown first, in this order; others follow alphabetically.
const std::vector<std::string>& headline_observables();
// Text of observable `key` of a summary, or "—" when absent.
std::string obs_text(const analysis::Summary& summary, const std::string& key);
// Value / error of observable `key`; nullopt when absent or not finite.
std::optional<double> obs_value(const analysis::Summary& summary, const std::string& key);
std::optional<double> obs_error(const analysis::Summary& summary, const std::string& key);
// A number of the summary's mean-field state (summary.json's `theory`): T_tr, T_rot, R,
// collision_rate of the steady state of a driven scene, R, tau, T_tr0 of the cooling state of
// an undriven one; nullopt when that state does not exist or has no such number.
std::optional<double> theory_number(const analysis::Theory& theory, const std::string& key);
// %.4g of a theory number; "—" when absent.
std::string theory_text(const analysis::Summary& summary, const std::string& key);
// The mean-field steady state of `scene` with r and/or r_t changed (analysis::theory_for);
// nullopt where none exists.
std::optional<theory::SteadyState> mean_field_steady(Scene scene, std::optional<double> r = {},
                                                     std::optional<double> r_t = {});
// The value of varied key `key` at a sweep point, as given; nullptr when not varied there.
const std::string* point_value(const analysis::SweepPoint& point, const std::string& key);
// A sweep point's varied keys and their values as given, ordered by key (as sweep.json
// stores them).
std::map<std::string, std::string> point_values(const analysis::SweepPoint& point);
// printf's %.*g (no substitute for non-finite x): 10 digits in figure data, 17 (reads back to
// the same double) in the run's CSV files.
std::string g_text(double x, int significant);
// Short numeric formatting for derived, labelled quantities ("n/a" when not finite).
std::string fmt(double x, int significant = 4);
// A PDG-rounded value(error) for a derived quantity (one error digit below 10 replicas).
std::string derived_text(double value, double error, int replicas);

// Manifest: provenance of the numbers in a report.
nlohmann::json build_manifest(std::span<const analysis::Summary> summaries,
                              const std::string& scene_label, const nlohmann::json& extra = {});
std::string manifest_markdown(const nlohmann::json& manifest);

// Figures (each writes its CSV + script into dir and renders them).
std::optional<Figure> snapshot_figure(const std::string& dir, const std::string& xyz,
                                      const std::string& name, const std::string& caption);
std::optional<Figure> distributions_figure(const std::string& dir, const analysis::Summary& summary,
                                           const std::string& histograms_csv,
                                           const std::string& name, const std::string& caption);
std::optional<Figure> sweep_figure(const std::string& dir, const analysis::Sweep& sweep,
                                   const std::string& name);
struct FdrCheck {
  std::string key;                // the varied frequency key
  std::string conclusion;         // the sentence for the report
  std::optional<double> f_agree;  // lowest f_dr from which on all agree with the highest
};
FdrCheck fdr_check(const analysis::Sweep& sweep);
std::optional<Figure> fdr_figure(const std::string& dir, const analysis::Sweep& sweep,
                                 const std::string& name);
std::optional<Figure> paper_fig2(const std::string& dir, const analysis::Sweep& sweep,
                                 const std::string& name);
std::optional<Figure> paper_fig4(const std::string& dir, const analysis::Sweep& sweep,
                                 const std::string& name);
// `cost` is cost.json, `levels` the numbers of its levels (summary_numbers_from_json).
std::optional<Figure> cost_figure(const std::string& dir, const nlohmann::json& cost,
                                  std::span<const analysis::Summary> levels,
                                  const std::string& name);
// "![caption](name.png)" plus links to SVG, CSV and script, or the reason there is no image.
std::string figure_markdown(const Figure& f, const std::string& prefix = "");

// report.md -> report.html in dir (pandoc, else a plain built-in converter).
std::string write_html(const std::string& dir, const std::string& title);

}  // namespace roughgas::reports
