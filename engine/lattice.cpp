#include "engine/lattice.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace roughgas::engine {
namespace {

// Above this N the near-hexagonal lattices reach every allowed area fraction, and the sheared
// search (about N²/10 small reductions) is not needed.
constexpr int kShearSearchMaxN = 4096;

// The shortest nonzero vector of the lattice spanned by (ax, 0) and (bx, by): Lagrange-Gauss
// reduction.
double shortest_vector(double ax, double bx, double by) {
  double ux = ax, uy = 0, vx = bx, vy = by;
  auto n2 = [](double x, double y) { return x * x + y * y; };
  if (n2(ux, uy) > n2(vx, vy)) std::swap(ux, vx), std::swap(uy, vy);
  for (int it = 0; it < 64; ++it) {
    const double mu = std::round((ux * vx + uy * vy) / n2(ux, uy));
    vx -= mu * ux;
    vy -= mu * uy;
    if (n2(vx, vy) >= n2(ux, uy)) break;
    std::swap(ux, vx), std::swap(uy, vy);
  }
  return std::sqrt(n2(ux, uy));
}

// Rows shifted by half a spacing (ny even) or not at all (ny odd), nx = ceil(N / ny).
Lattice near_hexagonal(int N) {
  Lattice best;
  const double L = 1.0;
  for (int ny = 1; ny <= 2 * N + 2; ++ny) {
    const int nx = (N + ny - 1) / ny;
    const double dx = L / nx, dy = L / ny;
    // Nearest sites: same row (dx), adjacent rows (diagonal when shifted), rows two apart
    // (2 dy), periodic images (L).
    double d = std::min(dx, L);
    if (ny % 2 == 0) {
      d = std::min(d, std::hypot(0.5 * dx, dy));
      if (ny >= 4) d = std::min(d, 2.0 * dy);
    } else if (ny >= 3) {
      d = std::min(d, dy);  // odd: rows are not shifted
    }
    if (d > best.spacing) best = {nx, ny, ny % 2 == 0 ? ny / 2 : 0, d};
  }
  return best;
}

// Every shear of every lattice of N..N + N/16 sites (small N, where the box holds too few
// rows for a near-hexagonal one to fit well).
Lattice sheared(int N) {
  Lattice best;
  const int slack = std::max(4, N / 16);
  for (int n = N; n <= N + slack; ++n)
    for (int ny = 1; ny <= n; ++ny) {
      if (n % ny != 0) continue;
      const int nx = n / ny;
      const double dx = 1.0 / nx, dy = 1.0 / ny;
      for (int m = 0; m < ny; ++m) {
        const double d = shortest_vector(dx, dx * m / ny, dy);
        if (d > best.spacing) best = {nx, ny, m, d};
      }
    }
  return best;
}

}  // namespace

Lattice best_lattice(int N, double need) {
  const Lattice h = near_hexagonal(N);
  if (h.spacing >= need || N > kShearSearchMaxN) return h;
  const Lattice s = sheared(N);
  return s.spacing > h.spacing ? s : h;
}

double lattice_area_fraction_limit(int N) {
  // A spacing g L >= 2 (1 + c) is N pi / L^2 <= N pi g^2 / (4 (1 + c)^2); a little margin
  // more keeps the rounding of L = sqrt(N pi / nu) on the safe side.
  const double g = best_lattice(N, 2.0).spacing;
  const double c = 2 * kLatticeClearance;
  return N * std::numbers::pi * g * g / (4.0 * (1 + c) * (1 + c));
}

}  // namespace roughgas::engine
