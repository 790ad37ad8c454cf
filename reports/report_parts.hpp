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

struct Table {
  std::vector<std::string> header;
  std::vector<std::vector<std::string>> rows;
  // Columns whose cells are Markdown already (links the report made), inserted as they are.
  std::vector<std::size_t> markdown_columns = {};
};
std::string markdown_table(const Table& t);
// The same table as a LaTeX tabular; value(uncertainty) cells become siunitx \num{...}.
// `notes` follow the table as footnote-size paragraphs under it (the full width, so the
// tabular stays narrow enough for a page).
std::string latex_table(const Table& t, const std::string& caption,
                        const std::vector<std::string>& notes = {});
// One cell: "1.92(6)" -> "\num{1.92(6)}", "3.2 (error unavailable)" -> "\num{3.2} (error
// unavailable)", anything else escaped as text.
std::string latex_cell(const std::string& text);

// What a table shows for observable `key`: its symbol, a few words, and its unit in the reduced
// units of docs/physics.md (a = M = 1, energies in T0, times in 1/ω0; "1": dimensionless).
// Keys without a row get the key itself and no unit.
struct ObservableLabel {
  std::string symbol, meaning, unit;
};
ObservableLabel observable_label(const std::string& key);
// "symbol (unit)" for a column header, "symbol" when dimensionless.
std::string column_label(const std::string& key);

// The observables shown first, in this order; others follow alphabetically.
const std::vector<std::string>& headline_observables();
// Text of observable `key` of a summary, or "—" when absent: a fitted exponent as
// value(statistical)(fit-range systematic) where the summary has both errors (summary.json's
// text_with_systematic), so no table drops the systematic. obs_text_both is the same.
std::string obs_text_both(const analysis::Summary& summary, const std::string& key);
// One word for how an observable was obtained ("mean", "ratio", "bootstrap", ...), from its
// method text.
std::string method_word(const std::string& method);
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
// The `#` line every CSV starts with: "# roughgas VERSION; scene NAME; seed S" (VERSION is
// the version with the git hash, e.g. 0.1.0+b123cee); csv_header (run_outputs.hpp) adds the
// replica range and the scene as JSON for a run's own files.
std::string provenance_line(const std::string& version, const std::string& scene,
                            std::uint64_t seed);
std::string provenance_line(const analysis::Summary& summary);
std::string provenance_line(const analysis::Sweep& sweep);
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
// The manifest as a Markdown list. methods_anchor given: the methods are not listed again but
// linked there (a report whose Methods section already lists them).
std::string manifest_markdown(const nlohmann::json& manifest,
                              const std::string& methods_anchor = "");

// Figures (each writes its CSV + script into dir and renders them).
// The snapshot figure's data file in a run folder (run_outputs.hpp), and the largest N it
// draws as disks; above it the figure is a coarse-grained map of density and spin.
inline constexpr const char* kSnapshotFigureData = "snapshot_figure.csv";
inline constexpr std::size_t kMaxSnapshotDisks = 16384;
// That file's text: `header` (csv_header), a "# snapshot figure:" line (kind, box, particles,
// cells), then x,y,radius,omega_z per disk, or per cell of a G x G grid its centre, area
// fraction and local spin temperature over the mean (<ω²>_cell / <ω²>; empty cell: NaN).
std::string snapshot_figure_data(const std::string& header, double box,
                                 const std::vector<double>& x, const std::vector<double>& y,
                                 const std::vector<double>& omega);
// Fig. 1 from SRC_DIR's snapshot_figure.csv (else its snapshot.xyz, as older run folders
// have), drawn into DIR: a PNG whose size does not grow with N, an SVG only for few disks.
std::optional<Figure> snapshot_figure(const std::string& dir, const std::string& src_dir,
                                      const std::string& name, const std::string& caption);
std::optional<Figure> distributions_figure(const std::string& dir, const analysis::Summary& summary,
                                           const std::string& histograms_csv,
                                           const std::string& name, const std::string& caption);
// α against the fit window |x| ≤ x_max (fits.*.alpha_vs_range), from the core out to the full
// range, with the quoted α, the α of the kurtosis and the paper's value as a band; nullopt
// when no fit has a scan.
std::optional<Figure> alpha_range_figure(const std::string& dir, const analysis::Summary& summary,
                                         const std::string& name, const std::string& caption);
// The symbol of a scene key on an axis ("collision.r_t" -> "r_t"; enhanced: gnuplot's
// "r_{t}").
std::string axis_symbol(const std::string& key, bool enhanced);
// One axis: T_tr, T_rot and R against it; two axes: a family of curves (one per value of the
// second). Mean-field lines are computed densely along the axis, not joined sweep points.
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
// `levels` are the numbers of the study's levels, one Summary each.
std::optional<Figure> cost_figure(const std::string& dir, const analysis::CostStudy& cost,
                                  std::span<const analysis::Summary> levels,
                                  const std::string& name);
// "![caption](name.png)" plus links to SVG, CSV and script, or the reason there is no image.
std::string figure_markdown(const Figure& f, const std::string& prefix = "");

// The <style> block of report.html (both converters): the page uses the window's width.
std::string report_css();
// report.md -> report.html in dir (pandoc, else a plain built-in converter).
std::string write_html(const std::string& dir, const std::string& title);

}  // namespace roughgas::reports
