#pragma once
// report.md (and report.html, results.tex, figures, manifest.json) of a run, a sweep, the
// paper or a cost study.
#include <nlohmann/json.hpp>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "analysis/cost_study.hpp"
#include "analysis/paper_record.hpp"
#include "analysis/summary.hpp"

namespace roughgas::reports {

// A result file that cannot be read, is not JSON or not what its name says (summary.json,
// sweep.json, cost.json, paper.json): what() is one line naming the file and what is wrong.
class MalformedResult : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// The report of one run (or merge) from its summary, with the CSV and XYZ files beside it in
// DIR (write_run_outputs). Without figures: report.md, results.tex and manifest.json only, no
// figures and no report.html (the points of `paper` and `cost`, whose own reports draw them;
// `roughgas report DIR` makes the rest).
void write_run_report(const std::string& dir, const analysis::Summary& summary,
                      bool figures = true);

// Rewrites DIR/manifest.json's wall_s, simulate_s, analyse_s and report_s with the summary's
// final cost (known only once the report is written), and its "files": every file of DIR the
// run wrote (names, no folder), which `--replace` removes and nothing else.
void update_manifest_cost(const std::string& dir, const analysis::Summary& summary,
                          const std::vector<std::string>& files = {});
// DIR/manifest.json's "files", when it is a readable run manifest that has one: plain names
// only (no '/', not "." or ".."). Empty when there is none (an older manifest, a sweep's).
std::optional<std::vector<std::string>> manifest_files(const std::string& dir);

// Reads whichever result DIR holds (paper.json, else sweep.json, else cost.json, else
// summary.json; the CSV files beside them) and writes its report files into DIR. Throws
// MalformedResult (report_parts.hpp; one line naming the file) when that result cannot be read
// or is malformed, std::runtime_error when DIR holds no result.
void write_report(const std::string& dir);

// The report of a cost study or of the paper from the typed twin of its (not yet written)
// cost.json / paper.json, so that file can follow the report as the folder's completion marker.
void write_cost_report(const std::string& dir, const analysis::CostStudy& cost);
void write_paper_report(const std::string& dir, const analysis::PaperRecord& paper);

// One row per sweep point: the varied keys, then value and error of every observable.
std::string sweep_csv(const analysis::Sweep& sweep);

// DIR/sweep.csv, the sweep report, and DIR/sweep.json last (the completion marker).
void write_sweep_outputs(const std::string& dir, const analysis::Sweep& sweep);

}  // namespace roughgas::reports
