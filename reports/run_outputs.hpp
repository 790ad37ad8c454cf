#pragma once
// The files `run` leaves in its output directory, each written to a temporary name and
// renamed, so an interrupted run never leaves a half-written file:
//   summary.json   the contract (DESIGN.md) plus extras
//   scene.toml     the resolved scene, every default filled in
//   replicas.csv   one row per replica
//   histograms.csv merged histograms of omega and v (scaled by each snapshot's sigma)
//   timeseries.csv every replica's sampling instants
//   replicas.bin   the replica results themselves (checksummed): what merge/report rebuild from
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "ensemble/replica.hpp"
#include "scene/scene.hpp"

namespace roughgas::reports {

// `# roughgas <version>; scene <name>; seed <s>; replicas <a>:<b>` plus the scene as JSON.
std::string csv_header(const nlohmann::json& summary);

std::string replicas_csv(const Scene& scene, const nlohmann::json& summary,
                         const std::vector<ReplicaResult>& results);
std::string histograms_csv(const nlohmann::json& summary,
                           const std::vector<ReplicaResult>& results);
std::string timeseries_csv(const nlohmann::json& summary,
                           const std::vector<ReplicaResult>& results);
// Extended XYZ of replica 0's final configuration (OVITO reads it): disks to scale, spin.
std::string snapshot_xyz(const ReplicaResult& replica0);

// Writes summary.json and the CSV/XYZ files into dir (which must exist).
void write_run_outputs(const std::string& dir, const Scene& scene, const nlohmann::json& summary,
                       const std::vector<ReplicaResult>& results);

}  // namespace roughgas::reports
