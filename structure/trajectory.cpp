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
    std::snprintf(line, sizeof line,
                  "Lattice=\"%.10g 0 0 0 %.10g 0 0 0 2\" "
                  "Properties=id:I:1:pos:R:3:velo:R:3:omega:R:1:radius:R:1 Time=%.10g "
                  "pbc=\"T T F\"\n",
                  f.box, f.box, f.time);
    out << line;
    for (std::size_t k = 0; k < f.x.size(); ++k) {
      std::snprintf(line, sizeof line, "%d %.7g %.7g 0 %.7g %.7g 0 %.7g 1\n", f.id[k], f.x[k],
                    f.y[k], f.vx[k], f.vy[k], f.omega.empty() ? 0.0f : f.omega[k]);
      out << line;
    }
  }
}

}  // namespace roughgas::structure
