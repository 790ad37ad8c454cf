#pragma once
// Trajectory frames for a multi-frame extended XYZ file (OVITO, ASE and VMD read it): frames
// every `every` collisions per particle from the first sampling instant, kept in single
// precision, each with the disks' stable ids.
#include <cstdint>
#include <limits>
#include <ostream>
#include <span>
#include <vector>

#include "engine/simulation.hpp"

namespace roughgas::structure {

struct TrajectoryFrame {
  double time = 0, box = 0;
  std::vector<std::int32_t> id;
  std::vector<float> x, y, vx, vy, omega;  // omega empty without rotation
};

class TrajectoryRecorder {
 public:
  TrajectoryRecorder() = default;
  TrajectoryRecorder(double t0, double interval, int frames)
      : t0_(t0), dt_(interval), wanted_(frames) {}
  double next_time() const {
    return static_cast<int>(frames_.size()) < wanted_
               ? t0_ + static_cast<double>(frames_.size()) * dt_
               : std::numeric_limits<double>::infinity();
  }
  void record(const engine::Snapshot& s);
  const std::vector<TrajectoryFrame>& frames() const { return frames_; }

  double t0_ = 0, dt_ = 0;
  int wanted_ = 0;
  std::vector<TrajectoryFrame> frames_;
};

// Writes the frames as extended XYZ: per frame the count, a comment line with
// Lattice="L 0 0 0 L 0 0 0 2" Properties=id:I:1:pos:R:3:velo:R:3:omega:R:1:radius:R:1 Time=t
// pbc="T T F", then one line per disk (z = 0, radius a = 1).
void write_extended_xyz(std::ostream& out, std::span<const TrajectoryFrame> frames);

}  // namespace roughgas::structure
