#pragma once
// The structure and dynamics observables in a report (summary.json "structure"): one CSV per
// curve (x, value, error, theory), a figure of the structure (g(r), S(k), number fluctuations,
// cluster sizes, pre-collision velocities, velocity correlations, autocorrelations), and a
// side-by-side comparison of two runs (the paper's "beyond the paper" section).
#include <span>
#include <string>

#include "analysis/summary.hpp"
#include "ensemble/replica.hpp"

namespace roughgas::reports {

// The "## Structure and dynamics" section of a run report: writes DIR/structure_<curve>.csv
// and the figures, returns the Markdown ("" when the summary has no structure).
std::string structure_section(const std::string& dir, const analysis::Summary& s);

// The same curves of several runs in one figure per observable (labels: one per summary), and
// a table of the structure observables side by side; returns the Markdown.
std::string structure_comparison(const std::string& dir, const std::string& prefix,
                                 std::span<const analysis::Summary> runs,
                                 std::span<const std::string> labels);

// DIR/trajectory-<K>.xyz for every replica K that recorded trajectory frames (extended XYZ,
// OVITO plays it as a movie).
void write_trajectories(const std::string& dir, std::span<const ReplicaResult> results);

}  // namespace roughgas::reports
