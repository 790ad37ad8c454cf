#pragma once
// The periodic box, one place: the minimum-image separation and the wrap of a position into
// [0, L). The other two places a wrap happens are tied to the cell grid and stay there: a
// particle leaving the box through a cell crossing (EventLoop::cross, which also counts its
// image) and cell coordinates (CellGrid::wrap).
#include <cmath>

namespace roughgas::engine {

// d - L round(d / L) for |d| < 3L/2 (any two positions of one box): two compares, no
// rounding, so the event loop's collision geometry keeps its exact bits.
inline double min_image(double d, double L) {
  const double half = 0.5 * L;
  if (d > half) d -= L;
  if (d < -half) d += L;
  return d;
}

// x wrapped into [0, L) (x = L after rounding: 0).
inline double wrap_position(double x, double L) {
  x -= L * std::floor(x / L);
  return x < L ? x : 0.0;
}

}  // namespace roughgas::engine
