#pragma once
// The engine's state: the particle records, how calendar entries name their events, and
// State, everything a checkpoint holds. Plain data with the queries every part of the engine
// needs; the event loop (engine/event_loop.hpp) is what changes it.
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <vector>

#include "engine/cell_grid.hpp"
#include "engine/cell_grid3.hpp"
#include "engine/event_calendar.hpp"
#include "engine/model.hpp"
#include "engine/simulation.hpp"

namespace roughgas::engine {

inline constexpr double kInf = std::numeric_limits<double>::infinity();
inline constexpr double kNever = -1e300;

// Renumber particles by cell at each re-basing from this N on (measured: see the bench); the
// event loop and the memory estimate both ask renumbers_by_cell().
#ifndef ROUGHGAS_RENUMBER_MIN_N
#define ROUGHGAS_RENUMBER_MIN_N 20000
#endif
inline constexpr int kRenumberMinN = ROUGHGAS_RENUMBER_MIN_N;
constexpr bool renumbers_by_cell(int N) {
  return N >= kRenumberMinN;
}  // "last collision" of a particle that never collided

// Event codes (>= 0: collision partner); z only in 3D. kNone (no crossing ever) is never
// stored in a calendar entry.
inline constexpr std::int32_t kCrossXp = -1, kCrossXm = -2, kCrossYp = -3, kCrossYm = -4,
                              kCrossZp = -5, kCrossZm = -6, kNone = -7;

// Calendar tag: the particle's collision count (low 29 bits; entries never outlive 2^28
// events, see EventLoop's rebase_every_) and the kind: 0 a collision (the partner is in the
// particle's record), 1..4 the crossing codes negated.
inline constexpr unsigned kKindBits = 3;
inline constexpr std::uint32_t kKindMask = (1u << kKindBits) - 1, kCountMask = (1u << 29) - 1;
constexpr std::uint32_t tag_of(std::uint32_t count, std::int32_t code) {
  return (count & kCountMask) << kKindBits | (code >= 0 ? 0u : static_cast<std::uint32_t>(-code));
}

// The hot state of one particle in one cache line: a prediction reads a candidate's
// position, velocity and clock together (one miss instead of five at large N), and the
// owner's best collision candidate so a cell crossing can keep it (see EventLoop::cross).
struct alignas(64) Particle {
  double x, y, vx, vy;  // position valid at clock t
  double t;
  double col_t;              // time of the best collision found by the last prediction
  std::uint32_t count;       // collisions so far (invalidates partners' events)
  std::uint32_t cell;        // cx | cy << 16
  std::int32_t col_partner;  // that collision's partner, -1 if none
  std::uint32_t col_stamp;   // partner's count when predicted
};
static_assert(sizeof(Particle) == 64, "one cache line, no padding (checkpointed raw)");

// The 3D record (dimension 3): the same fields with z; 80 bytes, cell = cx | cy << 10 | cz << 20.
struct alignas(16) Particle3 {
  double x, y, z, vx, vy, vz;
  double t;
  double col_t;
  std::uint32_t count;
  std::uint32_t cell;
  std::int32_t col_partner;
  std::uint32_t col_stamp;
};
static_assert(sizeof(Particle3) == 80, "no padding (checkpointed raw)");

// Periodic images a particle has crossed into since image tracking began: its unwrapped
// position is (x + L image.x, y + L image.y). Counted only at the box-edge crossings.
struct Image {
  std::int32_t x = 0, y = 0;
};
static_assert(sizeof(Image) == 8, "checkpointed raw");

struct Image3 {
  std::int32_t x = 0, y = 0, z = 0;
};

// The dimension's record, cell grid and image count: the state and the event loop are
// templates on D (2: disks, 3: spheres) over these.
template <int D>
struct Geometry;
template <>
struct Geometry<2> {
  using P = Particle;
  using Grid = CellGrid;
  using Img = Image;
  static constexpr P rest() { return P{0.0, 0.0, 0.0, 0.0, 0.0, kInf, 0u, 0u, -1, 0u}; }
};
template <>
struct Geometry<3> {
  using P = Particle3;
  using Grid = CellGrid3;
  using Img = Image3;
  static constexpr P rest() { return P{0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, kInf, 0u, 0u, -1, 0u}; }
};

template <int D>
struct StateT {
  static_assert(D == 2 || D == 3);
  using P = typename Geometry<D>::P;
  using Grid = typename Geometry<D>::Grid;
  using Img = typename Geometry<D>::Img;
  // Spin components per particle: omega_z in 2D, the vector in 3D (omega[3 k + c]).
  static constexpr std::size_t kSpin = D == 2 ? 1 : 3;

  // Geometry and arrays sized for the model (particles at the origin, at rest).
  StateT(const Model& m, std::uint64_t seed_, std::uint64_t stream_)
      : model(m), seed(seed_), stream(stream_), N(m.N), rot(m.has_rotation()) {
    grid.setup(m.box_length(), N);
    const auto n = static_cast<std::size_t>(N);
    p.assign(n, Geometry<D>::rest());
    if (rot) omega.assign(kSpin * n, 0.0);
    if (m.tc > 0.0) tlast.assign(n, kNever);
    cal.reset(n);
  }
  StateT(StateT&&) noexcept = default;
  StateT& operator=(StateT&&) noexcept = default;
  StateT(const StateT&) = delete;  // megabytes at large N: never by accident
  StateT& operator=(const StateT&) = delete;

  Model model;
  std::uint64_t seed = 0, stream = 0;
  int N = 0;
  bool rot = false;  // spins exist (model.has_rotation())
  Grid grid;

  // Particles. Spins stay a separate array: they never enter a prediction, kicks stream
  // through them, and Simulation::omega() is a span of them.
  std::vector<P> p;
  std::vector<double> omega;  // only with rotation; kSpin per particle
  std::vector<double> tlast;  // time of each particle's last collision; only with TC
  // Stable id of the disk in each slot; empty = identity (no renumbering since the start).
  std::vector<std::int32_t> id;
  // Images crossed per particle; empty unless tracked (Simulation::track_images, for the mean
  // squared displacement): off, it costs one empty() test per box-edge crossing.
  std::vector<Img> image;

  // One current event per particle (superseded entries are skipped by their count).
  EventCalendar cal;

  // Clocks: absolute time = off_hi + off_lo + now (double-double offset, kept exactly).
  double now = 0, off_hi = 0, off_lo = 0;
  double time_abs = 0;  // what time() reports
  std::uint64_t events_since_rebase = 0;

  // Driving: next kick k/f_dr with k = kicks done + 1, in the relative frame.
  std::uint64_t rot_kicks = 0, tr_kicks = 0;
  double next_rot = kInf, next_tr = kInf;

  Counters counters;
  double diss_comp = 0, inj_comp = 0;  // Kahan compensations of dissipated and injected
  // Running kinetic energies (units of T0), kept at O(1) per collision and O(N) per kick
  // (recomputed from the particles at each re-basing), their time integrals up to the instant
  // e_mark (relative frame) of the last change, with Kahan compensations. counters.E_tr_dt and
  // E_rot_dt are these extended to now at the end of each advance, so how a run is split into
  // advance calls never changes what is accumulated.
  double E_tr = 0, E_rot = 0, e_mark = 0, itr = 0, irot = 0, itr_comp = 0, irot_comp = 0;
  std::uint64_t events = 0, stale = 0, superseded = 0, rebases = 0, renumbers = 0;

  // Collapse guard: collisions in the current window, its start, the threshold.
  std::uint64_t guard_n = 0;
  double guard_t0 = 0, guard_eps = 0;

  // Absolute time to the current relative frame.
  double rel(double t_abs) const { return (t_abs - off_hi) - off_lo; }

  bool is_current(const Event& e) const {
    return (e.tag >> kKindBits) == (p[static_cast<std::size_t>(e.id)].count & kCountMask);
  }
  // A current entry's event: the collision partner (>= 0) or the crossing code.
  std::int32_t what_of(const Event& e) const {
    const auto kind = static_cast<std::int32_t>(e.tag & kKindMask);
    return kind == 0 ? p[static_cast<std::size_t>(e.id)].col_partner : -kind;
  }
  // The calendar's current entries (one per particle that has a finite event), by id.
  std::vector<Event> current_events() const {
    std::vector<Event> ev;
    ev.reserve(static_cast<std::size_t>(N));
    cal.for_each([&](const Event& e) {
      if (is_current(e)) ev.push_back(e);
    });
    std::sort(ev.begin(), ev.end(), [](const Event& a, const Event& b) { return a.id < b.id; });
    return ev;
  }

  // M <v_x^2>: sum v^2 / (D N).
  double T_tr() const {
    double s = 0;
    if constexpr (D == 2) {
      for (const P& q : p) s += q.vx * q.vx + q.vy * q.vy;
      return s / (2.0 * N);
    } else {
      for (const P& q : p) s += q.vx * q.vx + q.vy * q.vy + q.vz * q.vz;
      return s / (3.0 * N);
    }
  }
  // Fresh O(N) sums of the kinetic energies (units of T0).
  double E_tr_sum() const {
    if constexpr (D == 2) return N * T_tr();
    return 1.5 * N * T_tr();
  }
  double E_rot_sum() const {
    double s = 0;
    for (double o : omega) s += o * o;
    return 0.5 * model.q * s;
  }

  // Minimum gap of particle i to every other particle near it, at `now`.
  double gap_of(int i) const {
    const P& q = p[static_cast<std::size_t>(i)];
    const double xi = q.x + q.vx * (now - q.t), yi = q.y + q.vy * (now - q.t);
    double g = kInf;
    if constexpr (D == 2) {
      grid.for_neighbours(q.cell, [&](std::int32_t j, double sx, double sy) {
        if (j == i) return;
        const P& o = p[static_cast<std::size_t>(j)];
        const double xj = o.x + o.vx * (now - o.t) + sx;
        const double yj = o.y + o.vy * (now - o.t) + sy;
        g = std::min(g, std::hypot(xi - xj, yi - yj) - 2.0);
      });
    } else {
      const double zi = q.z + q.vz * (now - q.t);
      grid.for_neighbours(q.cell, [&](std::int32_t j, double sx, double sy, double sz) {
        if (j == i) return;
        const P& o = p[static_cast<std::size_t>(j)];
        const double xj = o.x + o.vx * (now - o.t) + sx;
        const double yj = o.y + o.vy * (now - o.t) + sy;
        const double zj = o.z + o.vz * (now - o.t) + sz;
        g = std::min(g, std::hypot(xi - xj, yi - yj, zi - zj) - 2.0);
      });
    }
    return g;
  }

  std::size_t bytes() const {
    auto b = [](const auto& v) { return v.capacity() * sizeof(v[0]); };
    return b(p) + b(omega) + b(tlast) + b(id) + b(image) + grid.bytes() + cal.bytes();
  }
};

using State = StateT<2>;
using State3 = StateT<3>;

}  // namespace roughgas::engine
