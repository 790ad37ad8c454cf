#pragma once
// Every pair of disks closer than r_max in the periodic box (minimum image), in O(N): a cell
// grid of cells at least r_max wide, each pair visited once from a half shell of cells.
// Boxes narrower than 3 r_max are searched pair by pair.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include "engine/periodic.hpp"

namespace roughgas::structure {

// f(i, j, dx, dy, r2) for each pair i != j with r2 = dx^2 + dy^2 < r_max^2, (dx, dy) = r_i - r_j
// by minimum image. Positions in [0, L).
template <class F>
void for_pairs(std::span<const double> x, std::span<const double> y, double L, double r_max,
               F&& f) {
  const std::size_t n = x.size();
  const double r2max = r_max * r_max;
  const auto wrap = [L](double d) { return engine::min_image(d, L); };
  const int nc = static_cast<int>(std::floor(L / r_max));
  if (nc < 3) {
    for (std::size_t i = 0; i < n; ++i)
      for (std::size_t j = i + 1; j < n; ++j) {
        const double dx = wrap(x[i] - x[j]), dy = wrap(y[i] - y[j]);
        const double r2 = dx * dx + dy * dy;
        if (r2 < r2max) f(i, j, dx, dy, r2);
      }
    return;
  }
  const double w = L / nc;
  const auto cell_of = [&](double v) {
    const int c = static_cast<int>(v / w);
    return c < 0 ? 0 : (c >= nc ? nc - 1 : c);
  };
  const auto ncell = static_cast<std::size_t>(nc) * static_cast<std::size_t>(nc);
  std::vector<std::uint32_t> start(ncell + 1, 0), order(n), cell(n);
  for (std::size_t i = 0; i < n; ++i) {
    cell[i] = static_cast<std::uint32_t>(cell_of(y[i]) * nc + cell_of(x[i]));
    ++start[cell[i] + 1];
  }
  for (std::size_t c = 0; c < ncell; ++c) start[c + 1] += start[c];
  {
    std::vector<std::uint32_t> fill(start.begin(), start.end() - 1);
    for (std::size_t i = 0; i < n; ++i) order[fill[cell[i]]++] = static_cast<std::uint32_t>(i);
  }
  // Half shell: the cell itself (pairs within it once) and four of its neighbours.
  static constexpr int kShell[4][2] = {{1, 0}, {-1, 1}, {0, 1}, {1, 1}};
  for (int cy = 0; cy < nc; ++cy) {
    for (int cx = 0; cx < nc; ++cx) {
      const std::size_t c = static_cast<std::size_t>(cy * nc + cx);
      for (std::uint32_t a = start[c]; a < start[c + 1]; ++a) {
        const std::size_t i = order[a];
        for (std::uint32_t b = a + 1; b < start[c + 1]; ++b) {
          const std::size_t j = order[b];
          const double dx = wrap(x[i] - x[j]), dy = wrap(y[i] - y[j]);
          const double r2 = dx * dx + dy * dy;
          if (r2 < r2max) f(i, j, dx, dy, r2);
        }
      }
      for (const auto& s : kShell) {
        const int ox = (cx + s[0] + nc) % nc, oy = (cy + s[1] + nc) % nc;
        const std::size_t o = static_cast<std::size_t>(oy * nc + ox);
        for (std::uint32_t a = start[c]; a < start[c + 1]; ++a) {
          const std::size_t i = order[a];
          for (std::uint32_t b = start[o]; b < start[o + 1]; ++b) {
            const std::size_t j = order[b];
            const double dx = wrap(x[i] - x[j]), dy = wrap(y[i] - y[j]);
            const double r2 = dx * dx + dy * dy;
            if (r2 < r2max) f(i, j, dx, dy, r2);
          }
        }
      }
    }
  }
}

// The same for spheres in a periodic cube: f(i, j, dx, dy, dz, r2) once per pair closer than
// r_max. Every cell against its 27 neighbours (distinct cells from 3 per side on), each pair
// taken once by i < j; cubes narrower than 3 r_max are searched pair by pair.
template <class F>
void for_pairs3(std::span<const double> x, std::span<const double> y, std::span<const double> z,
                double L, double r_max, F&& f) {
  const std::size_t n = x.size();
  const double r2max = r_max * r_max;
  const auto wrap = [L](double d) { return engine::min_image(d, L); };
  const auto visit = [&](std::size_t i, std::size_t j) {
    const double dx = wrap(x[i] - x[j]);
    if (dx * dx >= r2max) return;  // most pairs of a small cube end here
    const double dy = wrap(y[i] - y[j]), dz = wrap(z[i] - z[j]);
    const double r2 = dx * dx + dy * dy + dz * dz;
    if (r2 < r2max) f(i, j, dx, dy, dz, r2);
  };
  const int nc = static_cast<int>(std::floor(L / r_max));
  if (nc < 3) {
    for (std::size_t i = 0; i < n; ++i)
      for (std::size_t j = i + 1; j < n; ++j) visit(i, j);
    return;
  }
  const double w = L / nc;
  const auto cell_of = [&](double v) {
    const int c = static_cast<int>(v / w);
    return c < 0 ? 0 : (c >= nc ? nc - 1 : c);
  };
  const auto ncs = static_cast<std::size_t>(nc);
  const std::size_t ncell = ncs * ncs * ncs;
  std::vector<std::uint32_t> start(ncell + 1, 0), order(n), cell(n);
  for (std::size_t i = 0; i < n; ++i) {
    cell[i] = static_cast<std::uint32_t>((cell_of(z[i]) * nc + cell_of(y[i])) * nc + cell_of(x[i]));
    ++start[cell[i] + 1];
  }
  for (std::size_t c = 0; c < ncell; ++c) start[c + 1] += start[c];
  {
    std::vector<std::uint32_t> fill(start.begin(), start.end() - 1);
    for (std::size_t i = 0; i < n; ++i) order[fill[cell[i]]++] = static_cast<std::uint32_t>(i);
  }
  for (int cz = 0; cz < nc; ++cz)
    for (int cy = 0; cy < nc; ++cy)
      for (int cx = 0; cx < nc; ++cx) {
        const std::size_t c = static_cast<std::size_t>((cz * nc + cy) * nc + cx);
        for (int sz = -1; sz <= 1; ++sz)
          for (int sy = -1; sy <= 1; ++sy)
            for (int sx = -1; sx <= 1; ++sx) {
              const int ox = (cx + sx + nc) % nc, oy = (cy + sy + nc) % nc,
                        oz = (cz + sz + nc) % nc;
              const std::size_t o = static_cast<std::size_t>((oz * nc + oy) * nc + ox);
              for (std::uint32_t a = start[c]; a < start[c + 1]; ++a)
                for (std::uint32_t b = start[o]; b < start[o + 1]; ++b)
                  if (order[a] < order[b]) visit(order[a], order[b]);
            }
      }
}

}  // namespace roughgas::structure
