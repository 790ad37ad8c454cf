#pragma once
// The files `run` leaves in its output directory, each written to a temporary name and
// renamed, so an interrupted run never leaves a half-written file:
//   summary.json   every number of the run (docs/contracts.md), written last of all the
//                  folder's files (after the report): the completion marker
//   replicas.csv   one row per replica
//   histograms.csv merged histograms of omega and v (scaled by each snapshot's sigma)
//   timeseries.csv every replica's sampling instants
//   snapshot_figure.csv  the snapshot figure's data, bounded whatever N: replica 0's disks
//                  (N <= kMaxSnapshotDisks) or a coarse-grained map of density and spin
//   snapshot.xyz, fig1_snapshot.csv  replica 0's final configuration, every particle, when
//                  observe.particle_files (and collapse-replica-K.xyz of a collapsed replica)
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

// x, y, radius, omega_z of every particle of replica 0's final configuration.
std::string snapshot_particles_csv(const analysis::Summary& summary, const ReplicaResult& r0);

// Writes the CSV/XYZ files into dir (which must exist).
void write_run_outputs(const std::string& dir, const analysis::Summary& summary,
                       std::span<const ReplicaResult> results);
// DIR/summary.json; app/ writes it after the report, as the folder's completion marker.
void write_summary_json(const std::string& dir, const analysis::Summary& summary);

}  // namespace roughgas::reports
