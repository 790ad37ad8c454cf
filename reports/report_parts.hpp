#pragma once
// Pieces of the report shared by report.cpp, figures.cpp, latex.cpp and manifest.cpp.
// Rule for every writer here: a number shown in report.md is the "text" field of summary.json
// / sweep.json (PDG-rounded there), a JSON number dumped verbatim, or a labelled derived
// quantity (theory, ratios) computed from those files.
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "reports/gnuplot.hpp"

namespace roughgas::reports {

nlohmann::json read_json(const std::string& path);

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
std::string obs_text(const nlohmann::json& summary, const std::string& key);
// %.4g of a theory number; "—" when absent.
std::string theory_text(const nlohmann::json& summary, const std::string& key);
// Short numeric formatting for derived, labelled quantities.
std::string fmt(double x, int significant = 4);
// A PDG-rounded value(error) for a derived quantity (one error digit below 10 replicas).
std::string derived_text(double value, double error, int replicas);

// Manifest: provenance of the numbers in a report.
nlohmann::json build_manifest(const std::vector<nlohmann::json>& summaries,
                              const std::string& scene_label, const nlohmann::json& extra = {});
std::string manifest_markdown(const nlohmann::json& manifest);

// Figures (each writes its CSV + script into dir and renders them).
std::optional<Figure> snapshot_figure(const std::string& dir, const std::string& xyz,
                                      const std::string& name, const std::string& caption);
std::optional<Figure> distributions_figure(const std::string& dir, const nlohmann::json& summary,
                                           const std::string& histograms_csv,
                                           const std::string& name, const std::string& caption);
std::optional<Figure> sweep_figure(const std::string& dir, const nlohmann::json& sweep,
                                   const std::string& name);
struct FdrCheck {
  std::string key;                // the varied frequency key
  std::string conclusion;         // the sentence for the report
  std::optional<double> f_agree;  // lowest f_dr from which on all agree with the highest
};
FdrCheck fdr_check(const nlohmann::json& sweep);
std::optional<Figure> fdr_figure(const std::string& dir, const nlohmann::json& sweep,
                                 const std::string& name);
std::optional<Figure> paper_fig2(const std::string& dir, const nlohmann::json& sweep,
                                 const std::string& name);
std::optional<Figure> paper_fig4(const std::string& dir, const nlohmann::json& sweep,
                                 const std::string& name);
std::optional<Figure> cost_figure(const std::string& dir, const nlohmann::json& cost,
                                  const std::string& name);
// "![caption](name.png)" plus links to SVG, CSV and script, or the reason there is no image.
std::string figure_markdown(const Figure& f, const std::string& prefix = "");

// Mean-field numbers for a resolved scene JSON (summary["scene"]) with some keys changed.
struct MfPoint {
  bool exists = false;
  double T_tr = 0, T_rot = 0, R = 0, collision_rate = 0;
};
MfPoint mean_field(const nlohmann::json& scene, std::optional<double> r = {},
                   std::optional<double> r_t = {});
// A numeric scene value by dotted key ("collision.r"), if present.
std::optional<double> scene_number(const nlohmann::json& scene, const std::string& dotted);

// report.md -> report.html in dir (pandoc, else a plain built-in converter).
std::string write_html(const std::string& dir, const std::string& title);

}  // namespace roughgas::reports
