#include "reports/run_outputs.hpp"

#include <cstdio>
#include <sstream>

#include "analysis/distribution_fits.hpp"
#include "analysis/summarize.hpp"
#include "reports/report_parts.hpp"
#include "reports/structure_figures.hpp"
#include "reports/summary_json.hpp"
#include "scene/json.hpp"
#include "serial/bytes.hpp"

namespace roughgas::reports {

namespace {
// Text that reads back to the same double.
std::string num(double x) {
  return g_text(x, 17);
}
}  // namespace

std::string csv_header(const analysis::Summary& summary) {
  std::ostringstream o;
  const auto [a, b] = summary.replica_range.value_or(std::pair{0, summary.replicas});
  std::string first = provenance_line(summary);
  first.pop_back();  // the newline
  o << first << "; replicas " << a << ":" << b << "\n";
  o << "# scene: " << scene_to_json(summary.scene).dump() << "\n";
  return o.str();
}

std::string replicas_csv(const analysis::Summary& summary, std::span<const ReplicaResult> results) {
  const Scene& scene = summary.scene;
  std::ostringstream o;
  o << csv_header(summary);
  o << "replica,status,T_tr,T_rot,R,collision_rate,tc_fraction,kurtosis_omega,kurtosis_v,"
       "dissipation_rate,injection_rate,collisions,collisions_total,t_begin,t_end,cpu_s\n";
  const int N = scene.model.N;
  // Kurtoses as summary.json gives them: free of the finite-N bias of per-snapshot scaling.
  const double kw = analysis::finite_n_kurtosis_factor(N, 1),
               kv = analysis::finite_n_kurtosis_factor(N, 2);
  for (const auto& r : results) {
    const double span = r.t_end - r.t_begin;
    std::string status = r.status;
    for (char& c : status)
      if (c == ',' || c == '"') c = ';';
    o << r.index << "," << status << "," << num(r.T_tr.mean()) << "," << num(r.T_rot.mean()) << ","
      << num(r.T_rot.count() ? r.R() : 0.0) << "," << num(r.collision_rate(N)) << ","
      << num(r.collisions ? double(r.tc_collisions) / double(r.collisions) : 0.0) << ","
      << num(r.omega_scaled.count() ? kw * r.omega_scaled.kurtosis() : 0.0) << ","
      << num(r.v_scaled.count() ? kv * r.v_scaled.kurtosis() : 0.0) << ","
      << num(span > 0 ? r.dissipated / (N * span) : 0.0) << ","
      << num(span > 0 ? r.injected / (N * span) : 0.0) << "," << r.collisions << ","
      << r.collisions_total << "," << num(r.t_begin) << "," << num(r.t_end) << "," << num(r.cpu_s)
      << "\n";
  }
  return o.str();
}

std::string histograms_csv(const analysis::Summary& summary,
                           std::span<const ReplicaResult> results) {
  std::ostringstream o;
  o << csv_header(summary);
  o << "# x is (value - snapshot mean) / snapshot sigma; density = count / (total * width)\n";
  o << "quantity,bin_lo,bin_hi,count,density\n";
  for (const bool omega : {true, false}) {
    const auto h = analysis::merged_histogram(results, omega);
    if (!h) continue;
    const double total = static_cast<double>(h->total());
    for (std::size_t i = 0; i < h->bins(); ++i) {
      const double c = static_cast<double>(h->count(i));
      o << (omega ? "omega" : "v") << "," << num(h->bin_lo(i)) << "," << num(h->bin_hi(i)) << ","
        << h->count(i) << "," << num(total > 0 ? c / (total * h->bin_width()) : 0.0) << "\n";
    }
    o << (omega ? "omega" : "v") << ",-inf," << num(h->lo()) << "," << h->underflow() << ",0\n";
    o << (omega ? "omega" : "v") << "," << num(h->hi()) << ",inf," << h->overflow() << ",0\n";
  }
  return o.str();
}

std::string timeseries_csv(const analysis::Summary& summary,
                           std::span<const ReplicaResult> results) {
  std::ostringstream o;
  o << csv_header(summary);
  o << "# energies in units of T0, cumulative since t = 0 (whole system)\n";
  o << "replica,t,T_tr,T_rot,collisions,tc_collisions,injected,dissipated\n";
  for (const auto& r : results)
    for (const auto& p : r.series)
      o << r.index << "," << num(p.t) << "," << num(p.T_tr) << "," << num(p.T_rot) << ","
        << num(p.collisions) << "," << num(p.tc_collisions) << "," << num(p.injected) << ","
        << num(p.dissipated) << "\n";
  return o.str();
}

std::string snapshot_xyz(const ReplicaResult& r0) {
  const auto& s = r0.final_state;
  std::ostringstream o;
  o << s.x.size() << "\n";
  o << "Lattice=\"" << num(s.box) << " 0 0 0 " << num(s.box) << " 0 0 0 2\" Origin=\"0 0 -1\" "
    << "Properties=species:S:1:pos:R:3:velo:R:3:radius:R:1:omega_z:R:1 Time=" << num(s.time)
    << " pbc=\"T T F\"\n";
  const bool spin = !s.omega.empty();
  for (std::size_t i = 0; i < s.x.size(); ++i)
    o << "D " << num(s.x[i]) << " " << num(s.y[i]) << " 0 " << num(s.vx[i]) << " " << num(s.vy[i])
      << " 0 1 " << num(spin ? s.omega[i] : 0.0) << "\n";
  return o.str();
}

std::string snapshot_particles_csv(const analysis::Summary& summary, const ReplicaResult& r0) {
  const auto& s = r0.final_state;
  std::ostringstream o;
  o << csv_header(summary) << "# replica 0 at t = " << num(s.time) << ", box " << num(s.box)
    << "; lengths in units of the disk radius a\n"
    << "x,y,radius,omega_z\n";
  const bool spin = !s.omega.empty();
  for (std::size_t i = 0; i < s.x.size(); ++i)
    o << num(s.x[i]) << "," << num(s.y[i]) << ",1," << num(spin ? s.omega[i] : 0.0) << "\n";
  return o.str();
}

void write_run_outputs(const std::string& dir, const analysis::Summary& summary,
                       std::span<const ReplicaResult> results) {
  write_text_atomic(dir + "/replicas.csv", replicas_csv(summary, results));
  write_text_atomic(dir + "/histograms.csv", histograms_csv(summary, results));
  write_text_atomic(dir + "/timeseries.csv", timeseries_csv(summary, results));
  for (const auto& r : results) {
    if (r.final_state.x.empty()) continue;
    if (!r.ok()) {
      // A replica stopped by the collapse guard leaves its configuration for inspection.
      write_text_atomic(dir + "/collapse-replica-" + std::to_string(r.index) + ".xyz",
                        snapshot_xyz(r));
      continue;
    }
    if (r.index != 0) continue;
    // The snapshot figure's own data: bounded whatever N (disks, or a coarse-grained map).
    const auto& st = r.final_state;
    write_text_atomic(dir + "/" + kSnapshotFigureData,
                      snapshot_figure_data(csv_header(summary), st.box, st.x, st.y, st.omega));
    if (summary.scene.observe.particle_files) {
      write_text_atomic(dir + "/snapshot.xyz", snapshot_xyz(r));
      write_text_atomic(dir + "/fig1_snapshot.csv", snapshot_particles_csv(summary, r));
    }
  }
  write_trajectories(dir, results);  // [observe.trajectory] (structure_figures.hpp)
}

void write_summary_json(const std::string& dir, const analysis::Summary& summary) {
  write_text_atomic(dir + "/summary.json", to_json(summary).dump(2) + "\n");
}

}  // namespace roughgas::reports
