#pragma once
// The cell grid: the periodic box of side L cut into nc x nc square cells of side w >= 2
// (two radii), so contacts happen only between neighbouring cells; each cell lists the ids
// of the disks whose centres it holds, in K fixed slots (4 suffice when w < 2 sqrt 2).
// A cell is named by its packed coordinates cx | cy << 16 or by its row-major index.
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <vector>

namespace roughgas::engine {

class CellGrid {
 public:
  static constexpr double kCellSide = 2.4;  // target cell side (see setup)

  // Cells for N disks in a box of side L (tiny boxes: one cell list of all N).
  void setup(double box, int N) {
    L = box;
    // Cells of side w <= 2.4 radii (w >= 2: contacts only between neighbouring cells;
    // w < 2 sqrt 2: at most 4 centres per cell). Wider than the minimum w = 2 because at large
    // N memory decides: 1.6 cells per particle at nu = 0.34 instead of 2.3, and 17 % fewer
    // crossings (N = 10^6: 1.3 times faster; N = 11025: 5 % more instructions).
    nc = static_cast<int>(std::ceil(L / kCellSide));
    if (L / nc < 2.0 * (1.0 + 1e-9)) nc = static_cast<int>(std::floor(L / (2.0 * (1.0 + 1e-9))));
    nc = std::clamp(nc, 1, 65535);
    w = L / nc;
    // nc >= 3 gives 2 <= w < 2.67: at most 4 centres per cell. Tiny boxes: everything.
    K = nc >= 3 ? 4 : N;
    inv_w = 1.0 / w;
  }

  static int cx_of(std::uint32_t c) { return static_cast<int>(c & 0xffffu); }
  static int cy_of(std::uint32_t c) { return static_cast<int>(c >> 16); }
  static std::uint32_t pack(int cx, int cy) {
    return static_cast<std::uint32_t>(cx) | (static_cast<std::uint32_t>(cy) << 16);
  }
  // The cell holding the point (px, py) of [0, L)^2 (rounding at the edges clamped).
  std::uint32_t cell_of(double px, double py) const {
    const int cx = std::clamp(static_cast<int>(px * inv_w), 0, nc - 1);
    const int cy = std::clamp(static_cast<int>(py * inv_w), 0, nc - 1);
    return pack(cx, cy);
  }
  // Row-major index of a packed cell.
  std::size_t lin(std::uint32_t c) const {
    return static_cast<std::size_t>(c >> 16) * static_cast<std::size_t>(nc) + (c & 0xffffu);
  }
  std::size_t ncells() const { return static_cast<std::size_t>(nc) * static_cast<std::size_t>(nc); }

  void clear() {
    slots.assign(ncells() * static_cast<std::size_t>(K), -1);
    occ.assign(ncells(), 0);
  }
  void insert(std::size_t c, int i) {
    slots[c * static_cast<std::size_t>(K) + occ[c]] = i;
    ++occ[c];
  }
  void remove(std::size_t c, int i) {
    std::int32_t* sl = &slots[c * static_cast<std::size_t>(K)];
    const int last = occ[c] - 1;
    int m = 0;
    while (sl[m] != i) ++m;
    sl[m] = sl[last];
    sl[last] = -1;
    occ[c] = static_cast<std::uint8_t>(last);
  }
  // Lists every record of `records` (anything with a packed .cell) in its cell, in id order.
  template <class Records>
  void rebuild(const Records& records) {
    clear();
    const int n = static_cast<int>(records.size());
    for (int i = 0; i < n; ++i) insert(lin(records[static_cast<std::size_t>(i)].cell), i);
  }

  // Wraps cell coordinate a into [0, nc); returns the image shift (-L, 0, L) of what it holds.
  double wrap(int& a) const {
    if (a < 0) return a += nc, -L;
    if (a >= nc) return a -= nc, L;
    return 0.0;
  }
  // True when the 3x3 cells around (cx, cy) need no wrapping and hold K = 4 slots each.
  bool interior(int cx, int cy) const {
    return K == 4 && cx >= 1 && cy >= 1 && cx + 1 < nc && cy + 1 < nc;
  }
  // Calls f(j, shift_x, shift_y) for every particle j of the 3x3 cells around cell c.
  template <class F>
  void for_neighbours(std::uint32_t c, F&& f) const {
    const int cx = cx_of(c), cy = cy_of(c);
    for (int ey = -1; ey <= 1; ++ey) {
      int b = cy + ey;
      double sy = 0;
      if (b < 0) b += nc, sy = -L;
      if (b >= nc) b -= nc, sy = L;
      for (int ex = -1; ex <= 1; ++ex) {
        int a = cx + ex;
        double sx = 0;
        if (a < 0) a += nc, sx = -L;
        if (a >= nc) a -= nc, sx = L;
        const std::size_t cc = static_cast<std::size_t>(b) * nc + a;
        for (int m = 0; m < occ[cc]; ++m) f(slots[cc * static_cast<std::size_t>(K) + m], sx, sy);
      }
    }
  }

  std::size_t bytes() const {
    return slots.capacity() * sizeof(slots[0]) + occ.capacity() * sizeof(occ[0]);
  }

  double L = 0, w = 0, inv_w = 0;   // box side, cell side, 1 / w
  int nc = 1;                       // cells per side
  int K = 4;                        // slots per cell
  std::vector<std::int32_t> slots;  // slots[c K + m] for m < occ[c]; -1 beyond
  std::vector<std::uint8_t> occ;    // disks per cell
};

}  // namespace roughgas::engine
