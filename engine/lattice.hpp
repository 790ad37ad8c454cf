#pragma once
// The lattice of the initial state's dense start. Every lattice that tiles the periodic box
// (contains L Z²) has rows of nx sites spaced L/nx, ny rows spaced L/ny, row j shifted by
// j m / ny of a site spacing (0 <= m < ny); N disks take the first N of its nx ny sites.
// best_lattice searches the near-hexagonal ones (m = 0 or ny/2), O(N), and when those do not
// keep N disks apart at the requested box, at small N every shear m over nx ny = N..N + N/16.
#include <cstdint>

namespace roughgas::engine {

struct Lattice {
  int nx = 0, ny = 0, m = 0;
  double spacing = 0;  // the nearest-site distance in units of the box side L
};

// The lattice with the largest nearest-site distance found for N disks; `need` is the distance
// (in units of L) that suffices: the sheared search runs only when the near-hexagonal
// lattices fall short of it (need = 0: they always do not; need > 1: it always runs).
Lattice best_lattice(int N, double need);

// The largest area fraction N π a² / L² (a = 1) at which best_lattice keeps N disks apart;
// the scene refuses a larger one above the random start's range.
double lattice_area_fraction_limit(int N);

// Up to this area fraction the start tries random placement first, then the lattice.
inline constexpr double kRandomStartMaxAreaFraction = 0.5;

// Relative clearance the lattice start demands beyond contact (distance >= 2 (1 + this)).
inline constexpr double kLatticeClearance = 1e-9;

}  // namespace roughgas::engine
