#pragma once
// report.md (and report.html, figures) rebuilt from the files a run or sweep left in DIR.
#include <nlohmann/json.hpp>
#include <string>

namespace roughgas::reports {

// Reads DIR/summary.json or DIR/sweep.json (plus the CSV files beside them) and writes the
// report files into DIR. Throws std::runtime_error when DIR holds no result.
void write_report(const std::string& dir);

// One row per sweep point: the varied keys, then value and error of every observable.
std::string sweep_csv(const nlohmann::json& sweep);

// DIR/sweep.json, DIR/sweep.csv and the sweep report.
void write_sweep_outputs(const std::string& dir, const nlohmann::json& sweep);

}  // namespace roughgas::reports
