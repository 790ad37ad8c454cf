#pragma once
// report.md (and report.html, results.tex, figures, manifest.json) of a run, a sweep, the
// paper or a cost study.
#include <string>

#include "analysis/summary.hpp"

namespace roughgas::reports {

// The report of one run (or merge) from its summary, with the CSV and XYZ files beside it in
// DIR (write_run_outputs).
void write_run_report(const std::string& dir, const analysis::Summary& summary);

// Reads whichever result DIR holds (paper.json, else sweep.json, else cost.json, else
// summary.json; the CSV files beside them) and writes its report files into DIR. Throws
// std::runtime_error when DIR holds no result or a malformed one.
void write_report(const std::string& dir);

// One row per sweep point: the varied keys, then value and error of every observable.
std::string sweep_csv(const analysis::Sweep& sweep);

// DIR/sweep.json, DIR/sweep.csv and the sweep report.
void write_sweep_outputs(const std::string& dir, const analysis::Sweep& sweep);

}  // namespace roughgas::reports
