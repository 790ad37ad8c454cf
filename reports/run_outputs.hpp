#pragma once
// The files `run` leaves in its output directory, each written to a temporary name and
// renamed, so an interrupted run never leaves a half-written file:
//   summary.json   every number of the run (docs/contracts.md), written last of all the
//                  folder's files (after the report): the completion marker
//   replicas.csv   one row per replica
//   histograms.csv merged histograms of omega and v (scaled by each snapshot's sigma)
//   timeseries.csv every replica's sampling instants
//   snapshot.xyz   replica 0's final configuration (and collapse-replica-K.xyz)
// (scene.toml and replicas.bin are app/'s.)
#include <span>
#include <string>

#include "analysis/summary.hpp"
#include "ensemble/replica.hpp"

namespace roughgas::reports {

// `# roughgas <version>; scene <name>; seed <s>; replicas <a>:<b>` plus the scene as JSON.
std::string csv_header(const analysis::Summary& summary);

std::string replicas_csv(const analysis::Summary& summary, std::span<const ReplicaResult> results);
std::string histograms_csv(const analysis::Summary& summary,
                           std::span<const ReplicaResult> results);
std::string timeseries_csv(const analysis::Summary& summary,
                           std::span<const ReplicaResult> results);
// Extended XYZ of replica 0's final configuration (OVITO reads it): disks to scale, spin.
std::string snapshot_xyz(const ReplicaResult& replica0);

// Writes the CSV/XYZ files into dir (which must exist).
void write_run_outputs(const std::string& dir, const analysis::Summary& summary,
                       std::span<const ReplicaResult> results);
// DIR/summary.json; app/ writes it after the report, as the folder's completion marker.
void write_summary_json(const std::string& dir, const analysis::Summary& summary);

}  // namespace roughgas::reports
