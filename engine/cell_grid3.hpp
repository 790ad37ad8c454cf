#pragma once
// The cell grid of the periodic cube (dimension 3): nc^3 cubic cells of side 2 <= w < 2.8, so
// contacts happen only between the 27 cells around a sphere's; each cell lists its spheres in
// K = 16 fixed slots (a cube narrower than 2 sqrt 2 holds at most 14 centres 2 apart, the fcc
// unit cell's). A cell is named by its packed coordinates cx | cy << 10 | cz << 20 or by its
// index. The same interface as CellGrid where the event loop shares code with 2D.
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <vector>

namespace roughgas::engine {

class CellGrid3 {
 public:
  static constexpr int kMaxCells = 1023;  // per side (10 bits of the packed code)

  void setup(double box, int N) {
    L = box;
    nc = static_cast<int>(std::floor(L / (2.0 * (1.0 + 1e-9))));
    nc = std::clamp(nc, 1, kMaxCells);
    w = L / nc;
    // nc >= 3: at most 14 centres per cell (w < 2.8 < 2 sqrt 2). Tiny boxes: every cell could
    // hold everyone (the 27 neighbour cells then alias to periodic images, each a candidate).
    K = nc >= 3 ? 16 : N;
    inv_w = 1.0 / w;
  }

  static int cx_of(std::uint32_t c) { return static_cast<int>(c & 0x3ffu); }
  static int cy_of(std::uint32_t c) { return static_cast<int>(c >> 10 & 0x3ffu); }
  static int cz_of(std::uint32_t c) { return static_cast<int>(c >> 20); }
  static std::uint32_t pack(int cx, int cy, int cz) {
    return static_cast<std::uint32_t>(cx) | static_cast<std::uint32_t>(cy) << 10 |
           static_cast<std::uint32_t>(cz) << 20;
  }
  std::uint32_t cell_of(double px, double py, double pz) const {
    auto c = [&](double p) { return std::clamp(static_cast<int>(p * inv_w), 0, nc - 1); };
    return pack(c(px), c(py), c(pz));
  }
  std::size_t lin(std::uint32_t c) const {
    const auto n = static_cast<std::size_t>(nc);
    return (static_cast<std::size_t>(cz_of(c)) * n + static_cast<std::size_t>(cy_of(c))) * n +
           static_cast<std::size_t>(cx_of(c));
  }
  std::size_t ncells() const {
    const auto n = static_cast<std::size_t>(nc);
    return n * n * n;
  }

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
    const int last = static_cast<int>(occ[c]) - 1;
    int m = 0;
    while (sl[m] != i) ++m;
    sl[m] = sl[last];
    sl[last] = -1;
    occ[c] = static_cast<std::uint32_t>(last);
  }
  template <class Records>
  void rebuild(const Records& records) {
    clear();
    const int n = static_cast<int>(records.size());
    for (int i = 0; i < n; ++i) insert(lin(records[static_cast<std::size_t>(i)].cell), i);
  }

  double wrap(int& a) const {
    if (a < 0) return a += nc, -L;
    if (a >= nc) return a -= nc, L;
    return 0.0;
  }
  // Calls f(j, sx, sy, sz) for every sphere j of the 27 cells around cell c, with the image
  // shift of its cell.
  template <class F>
  void for_neighbours(std::uint32_t c, F&& f) const {
    const int cx = cx_of(c), cy = cy_of(c), cz = cz_of(c);
    for (int ez = -1; ez <= 1; ++ez) {
      int zc = cz + ez;
      const double sz = wrap(zc);
      for (int ey = -1; ey <= 1; ++ey) {
        int yc = cy + ey;
        const double sy = wrap(yc);
        for (int ex = -1; ex <= 1; ++ex) {
          int xc = cx + ex;
          const double sx = wrap(xc);
          const std::size_t cc = lin(pack(xc, yc, zc));
          for (std::uint32_t m = 0; m < occ[cc]; ++m)
            f(slots[cc * static_cast<std::size_t>(K) + m], sx, sy, sz);
        }
      }
    }
  }

  std::size_t bytes() const {
    return slots.capacity() * sizeof(slots[0]) + occ.capacity() * sizeof(occ[0]);
  }

  double L = 0, w = 0, inv_w = 0;
  int nc = 1;
  int K = 16;
  std::vector<std::int32_t> slots;
  std::vector<std::uint32_t> occ;  // 32 bits: a tiny box lists all N in one cell
};

}  // namespace roughgas::engine
