#include "structure/trajectory.hpp"

#include <cstdio>

namespace roughgas::structure {

void TrajectoryRecorder::record(const engine::Snapshot& s) {
  TrajectoryFrame f;
  f.time = s.time;
  f.box = s.box;
  f.id = s.id;
  const auto to_float = [](const std::vector<double>& v) {
    return std::vector<float>(v.begin(), v.end());
  };
  f.x = to_float(s.x);
  f.y = to_float(s.y);
  f.vx = to_float(s.vx);
  f.vy = to_float(s.vy);
  f.omega = to_float(s.omega);
  frames_.push_back(std::move(f));
}

void write_extended_xyz(std::ostream& out, std::span<const TrajectoryFrame> frames) {
  char line[256];
  for (const auto& f : frames) {
    out << f.x.size() << '\n';
    // The columns of snapshot.xyz (species, position, velocity, radius, omega_z; the disks in
    // the plane z = 0 of a cell from z = -1 to 1) with the stable id after the species, so
    // OVITO reads both files the same way and tracks particles across frames.
    std::snprintf(line, sizeof line,
                  "Lattice=\"%.10g 0 0 0 %.10g 0 0 0 2\" Origin=\"0 0 -1\" "
                  "Properties=species:S:1:id:I:1:pos:R:3:velo:R:3:radius:R:1:omega_z:R:1 "
                  "Time=%.10g pbc=\"T T F\"\n",
                  f.box, f.box, f.time);
    out << line;
    for (std::size_t k = 0; k < f.x.size(); ++k) {
      std::snprintf(line, sizeof line, "D %d %.7g %.7g 0 %.7g %.7g 0 1 %.7g\n", f.id[k], f.x[k],
                    f.y[k], f.vx[k], f.vy[k], f.omega.empty() ? 0.0f : f.omega[k]);
      out << line;
    }
  }
}

}  // namespace roughgas::structure
