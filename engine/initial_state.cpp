#include "engine/initial_state.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "engine/lattice.hpp"
#include "engine/random.hpp"

namespace roughgas::engine {
namespace {

bool overlaps_any(const State& s, double px, double py) {
  bool hit = false;
  s.grid.for_neighbours(s.grid.cell_of(px, py), [&](std::int32_t j, double sx, double sy) {
    const double ddx = px - (s.p[static_cast<std::size_t>(j)].x + sx);
    const double ddy = py - (s.p[static_cast<std::size_t>(j)].y + sy);
    hit |= ddx * ddx + ddy * ddy < 4.0 * (1.0 + 1e-12);
  });
  return hit;
}

// Random sequential placement; false when `budget` tries did not place everyone.
bool place_random(State& s, std::uint64_t budget, const std::atomic<bool>* stop) {
  const double L = s.grid.L;
  s.grid.clear();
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
  if (!(m.area_fraction > 0.0) || !(m.area_fraction < kClosePacking))
    bad("area_fraction must be in (0, close packing " + std::to_string(kClosePacking) + ")");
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
  if (!(m.box_length() <= kMaxBoxLength))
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

}  // namespace roughgas::engine
