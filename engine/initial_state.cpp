#include "engine/initial_state.hpp"

#include <algorithm>
#include <bit>
#include <cmath>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "engine/lattice.hpp"
#include "engine/prefetch.hpp"
#include "engine/random.hpp"

namespace roughgas::engine {
namespace {

// Random sequential placement; false when `budget` tries did not place everyone.
// At large N each try of the plain loop (below, kept for tiny boxes) was DRAM and TLB misses on
// the cell lists and on the records of the disks in them, which are placed in random order:
// 20 of the 30 s of preparing 10^7 disks. Placer makes the same decisions in batches of
// tries taken in cell order, so memory is swept instead of hit at random:
//  1. a batch of tries is drawn (the stream does not depend on the outcomes) and sorted by
//     cell;
//  2. in that order each try is tested against the disks placed before the batch, on a
//     compact copy of their positions (offsets from each cell's corner in 16-bit fixed
//     point, 4 slots per cell in 16 bytes, empty slots far away; a distance within kMargin
//     of contact there is decided by the exact test on the records);
//  3. the tries that pass are tested against each other (exact), giving for each try the
//     earlier tries of the batch it overlaps;
//  4. in try order, a try that passed is placed when none of those earlier ones was placed,
//     which is the decision of the plain loop, try by try;
//  5. the placed disks get their ids in try order and enter the cells in cell order (ids
//     ascending within a cell, as in the plain loop).
class Placer {
 public:
  explicit Placer(State& s) : s_(s), g_(s.grid), nc_(g_.nc), cells_(g_.ncells()) {}

  bool place(std::uint64_t budget, const std::atomic<bool>* stop) {
    Uniforms u{stream_key(s_.seed, s_.stream), kPosition, 0};
    const auto N = static_cast<std::size_t>(s_.N);
    const std::size_t batch = std::clamp<std::size_t>(N / 4, 1024, std::size_t{1} << 20);
    std::size_t placed = 0;
    std::uint64_t tries = 0;
    while (placed < N) {
      if (tries >= budget) return false;
      if (stop && stop->load(std::memory_order_relaxed)) throw Stopped();
      const auto b = static_cast<std::size_t>(std::min<std::uint64_t>(batch, budget - tries));
      const Uniforms start = u;
      draw(u, b);
      sort_by_cell();
      test_placed();
      find_conflicts();
      const std::size_t used = resolve(N - placed);
      assign(start, used, placed);
      enter(used);
      tries += used;
    }
    return true;
  }

 private:
  static constexpr std::size_t kAhead = 8;  // records prefetched ahead in cell order
  // Offsets in units of w / 8192 (w <= 2.67): within 1.7e-4 of the exact ones, so where
  // |d| <= 2 the d^2 of the copy is within 1.4e-3 of the exact one; only a d^2 within
  // kMargin of contact needs the exact test. An empty slot sits at -4 w, more than 3 w
  // from anything its cell's neighbours can hold.
  static constexpr int kUnits = 8192;
  static constexpr std::int16_t kEmpty = -32768;
  static constexpr double kContact = 4.0 * (1.0 + 1e-12), kMargin = 1e-2;
  static constexpr std::uint8_t kRejected = 0, kFree = 1, kPlaced = 2;
  struct alignas(16) Cell4 {
    std::int16_t x[4] = {kEmpty, kEmpty, kEmpty, kEmpty};
    std::int16_t y[4] = {kEmpty, kEmpty, kEmpty, kEmpty};
  };
  std::int16_t encode(double offset) const {
    return static_cast<std::int16_t>(std::clamp(std::lround(offset * to_units_), 0L, 16383L));
  }
  struct Try {
    double x, y;
    std::uint32_t lin;  // row-major cell index
    std::uint32_t k;    // place in the batch
  };

  double draw_x(Uniforms& u) const { return std::min(u.next() * g_.L, top_); }

  void draw(Uniforms& u, std::size_t b) {
    rec_.resize(b);
    for (std::size_t k = 0; k < b; ++k) {
      const double x = draw_x(u);
      const double y = draw_x(u);
      rec_[k] = Try{x, y, static_cast<std::uint32_t>(g_.lin(g_.cell_of(x, y))),
                    static_cast<std::uint32_t>(k)};
    }
  }

  // Stable LSD radix sort by cell: (cell, k) order.
  void sort_by_cell() {
    const std::size_t n = rec_.size();
    tmp_.resize(n);
    const int bits = std::max(1, static_cast<int>(std::bit_width(g_.ncells() - 1)));
    constexpr int kDigit = 12;
    std::vector<std::uint32_t> count(std::size_t{1} << kDigit);
    for (int shift = 0; shift < bits; shift += kDigit) {
      std::fill(count.begin(), count.end(), 0u);
      for (const Try& t : rec_) ++count[(t.lin >> shift) & ((1u << kDigit) - 1)];
      std::uint32_t sum = 0;
      for (auto& c : count) c = std::exchange(sum, sum + c);
      for (const Try& t : rec_) tmp_[count[(t.lin >> shift) & ((1u << kDigit) - 1)]++] = t;
      rec_.swap(tmp_);
    }
  }

  int cx_of(std::uint32_t lin) const {
    return static_cast<int>(lin % static_cast<std::uint32_t>(nc_));
  }
  int cy_of(std::uint32_t lin) const {
    return static_cast<int>(lin / static_cast<std::uint32_t>(nc_));
  }

  void fetch_rows(std::uint32_t lin) const {
    const int cx = cx_of(lin), cy = cy_of(lin);
    const int a0 = std::max(cx - 1, 0), a1 = std::min(cx + 1, nc_ - 1);
    for (int b = std::max(cy - 1, 0); b <= std::min(cy + 1, nc_ - 1); ++b) {
      const std::size_t row = static_cast<std::size_t>(b) * static_cast<std::size_t>(nc_);
      prefetch(&cells_[row + static_cast<std::size_t>(a0)]);
      prefetch(&cells_[row + static_cast<std::size_t>(a1)]);
    }
  }

  // 2. Against the disks placed before the batch.
  void test_placed() {
    flag_.assign(rec_.size(), kRejected);
    for (std::size_t a = 0; a < rec_.size(); ++a) {
      if (a + kAhead < rec_.size()) fetch_rows(rec_[a + kAhead].lin);
      if (!overlaps_placed(rec_[a])) flag_[rec_[a].k] = kFree;
    }
  }

  bool overlaps_placed(const Try& t) const {
    const int cx = cx_of(t.lin), cy = cy_of(t.lin);
    bool hit = false;
    for (int ey = -1; ey <= 1; ++ey) {
      int b = cy + ey;
      const double sy = g_.wrap(b);
      const double by = t.y - (b * g_.w + sy);
      for (int ex = -1; ex <= 1; ++ex) {
        int a = cx + ex;
        const double sx = g_.wrap(a);
        const double bx = t.x - (a * g_.w + sx);
        const std::size_t cc = static_cast<std::size_t>(b) * static_cast<std::size_t>(nc_) +
                               static_cast<std::size_t>(a);
        const Cell4& k = cells_[cc];
        for (int m = 0; m < 4; ++m) {
          const double dx = bx - k.x[m] * unit_, dy = by - k.y[m] * unit_;
          const double d2 = dx * dx + dy * dy;
          if (d2 < kContact - kMargin) return true;
          if (d2 <= kContact + kMargin) {  // the exact test of the plain loop
            const auto j = static_cast<std::size_t>(g_.slots[cc * 4 + static_cast<std::size_t>(m)]);
            const double ddx = t.x - (s_.p[j].x + sx);
            const double ddy = t.y - (s_.p[j].y + sy);
            hit |= ddx * ddx + ddy * ddy < kContact;
          }
        }
      }
    }
    return hit;
  }

  // 3. The tries that passed, against the earlier ones of the batch that passed: edges
  // (later k, earlier k) of the pairs that overlap. In cell order; interior cells walk one
  // pointer per row of neighbours, cells at the box edges search.
  void find_conflicts() {
    tmp_.clear();
    for (const Try& t : rec_)
      if (flag_[t.k] == kFree) tmp_.push_back(t);
    const std::vector<Try>& f = tmp_;
    edges_.clear();
    auto test = [&](const Try& later, const Try& earlier, double sx, double sy) {
      if (earlier.k >= later.k) return;
      const double ddx = later.x - (earlier.x + sx);
      const double ddy = later.y - (earlier.y + sy);
      if (ddx * ddx + ddy * ddy < kContact) edges_.push_back({later.k, earlier.k});
    };
    std::size_t ptr[3] = {0, 0, 0};
    const auto nc = static_cast<std::int64_t>(nc_);
    for (const Try& t : f) {
      const int cx = cx_of(t.lin), cy = cy_of(t.lin);
      if (cx >= 1 && cy >= 1 && cx + 1 < nc_ && cy + 1 < nc_) {
        for (int r = 0; r < 3; ++r) {
          const std::int64_t lo = static_cast<std::int64_t>(t.lin) + (r - 1) * nc - 1;
          std::size_t& q = ptr[r];
          while (q < f.size() && static_cast<std::int64_t>(f[q].lin) < lo) ++q;
          for (std::size_t z = q; z < f.size() && static_cast<std::int64_t>(f[z].lin) <= lo + 2;
               ++z)
            test(t, f[z], 0.0, 0.0);
        }
        continue;
      }
      for (int ey = -1; ey <= 1; ++ey) {
        int b = cy + ey;
        const double sy = g_.wrap(b);
        for (int ex = -1; ex <= 1; ++ex) {
          int a = cx + ex;
          const double sx = g_.wrap(a);
          const auto lin = static_cast<std::uint32_t>(b * nc + a);
          auto z = std::lower_bound(f.begin(), f.end(), lin,
                                    [](const Try& e, std::uint32_t v) { return e.lin < v; });
          for (; z != f.end() && z->lin == lin; ++z) test(t, *z, sx, sy);
        }
      }
    }
    std::sort(edges_.begin(), edges_.end());
  }

  // 4. The decisions in try order, up to the try that places the last disk needed; returns
  // the tries used.
  std::size_t resolve(std::size_t needed) {
    std::size_t e = 0, got = 0;
    for (std::size_t k = 0; k < flag_.size(); ++k) {
      const auto kk = static_cast<std::uint32_t>(k);
      bool free = flag_[k] == kFree;
      for (; e < edges_.size() && edges_[e].first == kk; ++e)
        free = free && flag_[edges_[e].second] != kPlaced;
      flag_[k] = free ? kPlaced : kRejected;
      if (free && ++got == needed) return k + 1;
    }
    return flag_.size();
  }

  // 5a. Ids and records in try order (the batch's stream drawn again: writes in id order).
  void assign(Uniforms u, std::size_t used, std::size_t& placed) {
    id_.resize(used);
    for (std::size_t k = 0; k < used; ++k) {
      const double x = draw_x(u);
      const double y = draw_x(u);
      if (flag_[k] != kPlaced) continue;
      Particle& q = s_.p[placed];
      q.x = x;
      q.y = y;
      q.cell = g_.cell_of(x, y);
      id_[k] = static_cast<std::int32_t>(placed++);
    }
  }

  // 5b. Into the cell lists and the compact copy, in cell order.
  void enter(std::size_t used) {
    for (std::size_t a = 0; a < rec_.size(); ++a) {
      if (a + kAhead < rec_.size()) {
        const std::uint32_t ahead = rec_[a + kAhead].lin;
        prefetch(&cells_[ahead]);
        prefetch(&g_.occ[ahead]);
        prefetch(&g_.slots[std::size_t{ahead} * 4]);
      }
      const Try& t = rec_[a];
      if (t.k >= used || flag_[t.k] != kPlaced) continue;
      const std::size_t c = t.lin;
      Cell4& k = cells_[c];
      const int m = g_.occ[c];
      k.x[m] = encode(t.x - cx_of(t.lin) * g_.w);
      k.y[m] = encode(t.y - cy_of(t.lin) * g_.w);
      g_.insert(c, id_[t.k]);
    }
  }

  State& s_;
  CellGrid& g_;
  int nc_;
  double top_ = std::nextafter(g_.L, 0.0);
  double unit_ = g_.w / kUnits, to_units_ = kUnits / g_.w;
  std::vector<Cell4> cells_;
  std::vector<Try> rec_, tmp_;
  std::vector<std::uint8_t> flag_;
  std::vector<std::int32_t> id_;
  std::vector<std::pair<std::uint32_t, std::uint32_t>> edges_;
};

// The original placement, for grids whose cells are not 4 slots (tiny boxes).
bool overlaps_any(const State& s, double px, double py) {
  bool hit = false;
  s.grid.for_neighbours(s.grid.cell_of(px, py), [&](std::int32_t j, double sx, double sy) {
    const double ddx = px - (s.p[static_cast<std::size_t>(j)].x + sx);
    const double ddy = py - (s.p[static_cast<std::size_t>(j)].y + sy);
    hit |= ddx * ddx + ddy * ddy < 4.0 * (1.0 + 1e-12);
  });
  return hit;
}

bool place_random(State& s, std::uint64_t budget, const std::atomic<bool>* stop) {
  s.grid.clear();
  // The batched placer keeps a 16-byte copy per cell: in a dilute gas (many cells per disk)
  // the plain loop, which decides the same placement, needs none.
  if (s.grid.K == 4 && s.grid.nc >= 3 && s.grid.ncells() <= 16 * static_cast<std::size_t>(s.N))
    return Placer(s).place(budget, stop);
  const double L = s.grid.L;
  Uniforms u{stream_key(s.seed, s.stream), kPosition, 0};
  std::uint64_t tries = 0;
  for (int i = 0; i < s.N; ++i) {
    for (;;) {
      if (++tries > budget) return false;
      if ((tries & 4095u) == 0 && stop && stop->load(std::memory_order_relaxed)) throw Stopped();
      const double px = std::min(u.next() * L, std::nextafter(L, 0.0));
      const double py = std::min(u.next() * L, std::nextafter(L, 0.0));
      if (overlaps_any(s, px, py)) continue;
      Particle& q = s.p[static_cast<std::size_t>(i)];
      q.x = px;
      q.y = py;
      q.cell = s.grid.cell_of(px, py);
      s.grid.insert(s.grid.lin(q.cell), i);
      break;
    }
  }
  return true;
}

// The lattice start (engine/lattice.hpp); false when no lattice keeps the disks apart.
bool place_lattice(State& s) {
  const int N = s.N;
  const double L = s.grid.L;
  const double need = 2.0 * (1.0 + kLatticeClearance);
  const Lattice lat = best_lattice(N, need / L);
  if (lat.spacing * L < need) return false;
  const double dx = L / lat.nx, dy = L / lat.ny;
  for (int i = 0; i < N; ++i) {
    const int row = i / lat.nx, col = i % lat.nx;
    // Row j is shifted by frac(j m / ny) of a spacing (exactly 0 or 0.5 when m = ny / 2).
    const double shift =
        static_cast<double>(static_cast<std::int64_t>(row) * lat.m % lat.ny) / lat.ny;
    Particle& q = s.p[static_cast<std::size_t>(i)];
    q.x = (col + 0.25 + shift) * dx;
    if (q.x >= L) q.x -= L;
    q.y = (row + 0.5) * dy;
    q.cell = s.grid.cell_of(q.x, q.y);
  }
  s.grid.rebuild(s.p);
  return true;
}

void init_velocities(State& s) {
  const Model& m = s.model;
  const int N = s.N;
  Normals g{stream_key(s.seed, s.stream), kVelocity, 0};
  double mx = 0, my = 0;
  const double sd = std::sqrt(m.T_tr0);
  for (Particle& q : s.p) {
    q.vx = sd * g.next();
    q.vy = sd * g.next();
    mx += q.vx;
    my += q.vy;
  }
  mx /= N;
  my /= N;
  for (Particle& q : s.p) {
    q.vx -= mx;
    q.vy -= my;
  }
  const double T = s.T_tr();
  if (T > 0) {
    const double f = std::sqrt(m.T_tr0 / T);
    for (Particle& q : s.p) {
      q.vx *= f;
      q.vy *= f;
    }
  }
  if (s.rot) {
    Normals h{stream_key(s.seed, s.stream), kSpin, 0};
    const double so = std::sqrt(m.T_rot0 / m.q);
    double sum = 0;
    for (auto& o : s.omega) {
      o = so * h.next();
      sum += o * o;
    }
    const double Tr = m.q * sum / N;
    if (Tr > 0) {
      const double f = std::sqrt(m.T_rot0 / Tr);
      for (auto& o : s.omega) o *= f;
    }
  }
}

}  // namespace

void validate(const Model& m) {
  auto bad = [](const std::string& what) { throw std::invalid_argument("engine: " + what); };
  if (m.N < 1) bad("N must be >= 1");
  if (m.dimension != 2 && m.dimension != 3) bad("dimension must be 2 or 3");
  if (m.dimension == 3) {
    validate_3d(m);
  } else if (!(m.area_fraction > 0.0) || !(m.area_fraction < kClosePacking)) {
    bad("area_fraction must be in (0, close packing " + std::to_string(kClosePacking) + ")");
  }
  if (!(m.q > 0.0) || !std::isfinite(m.q)) bad("q must be > 0");
  if (!(m.r >= 0.0 && m.r <= 1.0)) bad("r must be in [0, 1]");
  if (!(m.r_t >= -1.0 && m.r_t <= 1.0)) bad("r_t must be in [-1, 1]");
  if (!(m.tc >= 0.0) || !std::isfinite(m.tc)) bad("tc must be >= 0");
  if (!(m.T_tr0 >= 0.0) || !std::isfinite(m.T_tr0)) bad("T_tr0 must be >= 0");
  if (!(m.T_rot0 >= 0.0) || !std::isfinite(m.T_rot0)) bad("T_rot0 must be >= 0");
  for (const auto* d : {&m.rotational, &m.translational}) {
    if (!d->has_value()) continue;
    if (!((*d)->f_dr > 0.0) || !std::isfinite((*d)->f_dr)) bad("f_dr must be > 0");
    if (!((*d)->T_dr >= 0.0) || !std::isfinite((*d)->T_dr)) bad("T_dr must be >= 0");
  }
  if (m.box_length() < 2.0) bad("box smaller than one diameter");
  if (m.dimension == 2 && !(m.box_length() <= kMaxBoxLength))
    bad("box side " + std::to_string(m.box_length()) + " above the cell grid's " +
        std::to_string(kMaxBoxLength));
}

State initial_state(const Model& m, std::uint64_t seed, std::uint64_t stream,
                    const std::atomic<bool>* stop) {
  State s(m, seed, stream);
  const auto n = static_cast<std::uint64_t>(s.N);
  const bool placed =
      (m.area_fraction <= kRandomStartMaxAreaFraction && place_random(s, 1000 * n + 10000, stop)) ||
      place_lattice(s) || place_random(s, 100000 * n + 100000, stop);
  if (!placed) throw std::invalid_argument("engine: cannot place the disks at this area fraction");
  init_velocities(s);
  return s;
}

State initial_state_from(const Model& m, const Configuration& c, std::uint64_t seed,
                         std::uint64_t stream) {
  State s(m, seed, stream);
  const auto n = static_cast<std::size_t>(s.N);
  const double L = s.grid.L;
  if (c.x.size() != n || c.y.size() != n || (!c.vx.empty() && c.vx.size() != n) ||
      c.vy.size() != c.vx.size() || (!c.omega.empty() && c.omega.size() != n))
    throw std::invalid_argument("engine: the initial configuration does not hold N disks");
  for (std::size_t i = 0; i < n; ++i) {
    if (!(c.x[i] >= 0.0 && c.x[i] < L && c.y[i] >= 0.0 && c.y[i] < L))
      throw std::invalid_argument("engine: an initial position lies outside the box");
    Particle& q = s.p[i];
    q.x = c.x[i];
    q.y = c.y[i];
    q.cell = s.grid.cell_of(q.x, q.y);
  }
  s.grid.rebuild(s.p);
  // Drawn as always (the streams stay those of initial_state), then replaced where given.
  init_velocities(s);
  if (!c.vx.empty())
    for (std::size_t i = 0; i < n; ++i) {
      s.p[i].vx = c.vx[i];
      s.p[i].vy = c.vy[i];
    }
  if (!c.omega.empty() && s.rot)
    for (std::size_t i = 0; i < n; ++i) s.omega[i] = c.omega[i];
  return s;
}

}  // namespace roughgas::engine
