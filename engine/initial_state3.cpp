// The initial state of spheres (dimension 3): engine/initial_state.hpp.
#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>
#include <string>

#include "engine/initial_state.hpp"
#include "engine/random.hpp"

namespace roughgas::engine {
namespace {

// Densest packing of equal spheres, pi / (3 sqrt 2).
constexpr double kClosePacking3 = std::numbers::pi / (3.0 * std::numbers::sqrt2);

bool overlaps_any(const State3& s, double px, double py, double pz) {
  bool hit = false;
  s.grid.for_neighbours(
      s.grid.cell_of(px, py, pz), [&](std::int32_t j, double sx, double sy, double sz) {
        const Particle3& o = s.p[static_cast<std::size_t>(j)];
        const double dx = px - (o.x + sx), dy = py - (o.y + sy), dz = pz - (o.z + sz);
        hit |= dx * dx + dy * dy + dz * dz < 4.0 * (1.0 + 1e-12);
      });
  return hit;
}

// Random sequential placement; false when `budget` tries did not place everyone.
bool place_random(State3& s, std::uint64_t budget, const std::atomic<bool>* stop) {
  const double L = s.grid.L;
  s.grid.clear();
  Uniforms u{stream_key(s.seed, s.stream), kPosition, 0};
  std::uint64_t tries = 0;
  const double top = std::nextafter(L, 0.0);
  for (int i = 0; i < s.N; ++i) {
    for (;;) {
      if (++tries > budget) return false;
      if ((tries & 4095u) == 0 && stop && stop->load(std::memory_order_relaxed)) throw Stopped();
      const double px = std::min(u.next() * L, top);
      const double py = std::min(u.next() * L, top);
      const double pz = std::min(u.next() * L, top);
      if (overlaps_any(s, px, py, pz)) continue;
      Particle3& q = s.p[static_cast<std::size_t>(i)];
      q.x = px, q.y = py, q.z = pz;
      q.cell = s.grid.cell_of(px, py, pz);
      s.grid.insert(s.grid.lin(q.cell), i);
      break;
    }
  }
  return true;
}

// The lattice start: of the simple cubic, bcc and fcc lattices of mx x my x mz cells that
// hold at least N sites in the cube, the one whose nearest sites are farthest apart; the first
// N sites are taken. At N >= 64 it keeps spheres apart up to phi = 0.494 (freezing) and beyond
// (tests/engine: every N from 64 to 3000 and large N).
bool place_lattice(State3& s) {
  const int N = s.N;
  const double L = s.grid.L;
  int best_b = 0, best_m[3] = {0, 0, 0};
  double best_d = 0;
  for (int b : {1, 2, 4}) {
    const int M = static_cast<int>(std::ceil(std::cbrt(static_cast<double>(N) / b))) + 2;
    for (int mz = 1; mz <= M; ++mz) {
      for (int my = mz; my <= M; ++my) {
        const long long per = static_cast<long long>(b) * my * mz;
        const int mx = static_cast<int>(std::max<long long>(1, (N + per - 1) / per));
        const double sx = L / mx, sy = L / my, sz = L / mz;
        double d = std::min({sx, sy, sz});
        if (b == 2) d = std::min(d, 0.5 * std::sqrt(sx * sx + sy * sy + sz * sz));
        if (b == 4)
          d = std::min(
              {d, 0.5 * std::hypot(sx, sy), 0.5 * std::hypot(sy, sz), 0.5 * std::hypot(sx, sz)});
        if (d > best_d) best_d = d, best_b = b, best_m[0] = mx, best_m[1] = my, best_m[2] = mz;
      }
    }
  }
  if (best_d < 2.0 * (1.0 + 1e-9)) return false;
  static constexpr double kBasis[4][3] = {{0, 0, 0}, {0.5, 0.5, 0}, {0.5, 0, 0.5}, {0, 0.5, 0.5}};
  static constexpr double kBcc[2][3] = {{0, 0, 0}, {0.5, 0.5, 0.5}};
  const double sx = L / best_m[0], sy = L / best_m[1], sz = L / best_m[2];
  int i = 0;
  for (int cz = 0; cz < best_m[2] && i < N; ++cz)
    for (int cy = 0; cy < best_m[1] && i < N; ++cy)
      for (int cx = 0; cx < best_m[0] && i < N; ++cx)
        for (int k = 0; k < best_b && i < N; ++k, ++i) {
          const double* f = best_b == 2 ? kBcc[k] : kBasis[k];
          Particle3& q = s.p[static_cast<std::size_t>(i)];
          // Off the cell walls by a quarter cell (no site on a cell boundary).
          q.x = (cx + 0.25 + f[0]) * sx;
          q.y = (cy + 0.25 + f[1]) * sy;
          q.z = (cz + 0.25 + f[2]) * sz;
          q.x = std::min(q.x, std::nextafter(L, 0.0));
          q.y = std::min(q.y, std::nextafter(L, 0.0));
          q.z = std::min(q.z, std::nextafter(L, 0.0));
          q.cell = s.grid.cell_of(q.x, q.y, q.z);
        }
  s.grid.rebuild(s.p);
  return true;
}

void init_velocities(State3& s) {
  const Model& m = s.model;
  const int N = s.N;
  Normals g{stream_key(s.seed, s.stream), kVelocity, 0};
  double mean[3] = {0, 0, 0};
  const double sd = std::sqrt(m.T_tr0);
  for (Particle3& q : s.p) {
    q.vx = sd * g.next();
    q.vy = sd * g.next();
    q.vz = sd * g.next();
    mean[0] += q.vx, mean[1] += q.vy, mean[2] += q.vz;
  }
  for (double& c : mean) c /= N;
  for (Particle3& q : s.p) q.vx -= mean[0], q.vy -= mean[1], q.vz -= mean[2];
  const double T = s.T_tr();
  if (T > 0) {
    const double f = std::sqrt(m.T_tr0 / T);
    for (Particle3& q : s.p) q.vx *= f, q.vy *= f, q.vz *= f;
  }
  if (s.rot) {
    Normals h{stream_key(s.seed, s.stream), kSpin, 0};
    const double so = std::sqrt(m.T_rot0 / m.q);
    double sum = 0;
    for (auto& o : s.omega) {
      o = so * h.next();
      sum += o * o;
    }
    const double Tr = m.q * sum / (3.0 * N);  // I <|omega|^2> / 3
    if (Tr > 0) {
      const double f = std::sqrt(m.T_rot0 / Tr);
      for (auto& o : s.omega) o *= f;
    }
  }
}

}  // namespace

void validate_3d(const Model& m) {
  auto bad = [](const std::string& what) { throw std::invalid_argument("engine: " + what); };
  if (!(m.volume_fraction > 0.0) || !(m.volume_fraction < kClosePacking3))
    bad("volume_fraction must be in (0, close packing " + std::to_string(kClosePacking3) + ")");
  if (!(m.box_length() <= kMaxBoxLength3))
    bad("cube side " + std::to_string(m.box_length()) + " above the 3D cell grid's " +
        std::to_string(kMaxBoxLength3));
}

State3 initial_state_3d(const Model& m, std::uint64_t seed, std::uint64_t stream,
                        const std::atomic<bool>* stop) {
  State3 s(m, seed, stream);
  const auto n = static_cast<std::uint64_t>(s.N);
  // Random placement is quick far below its jamming limit (phi ~ 0.38); above 0.2 the lattice.
  const bool placed = (m.volume_fraction <= 0.2 && place_random(s, 1000 * n + 10000, stop)) ||
                      place_lattice(s) || place_random(s, 100000 * n + 100000, stop);
  if (!placed)
    throw std::invalid_argument("engine: cannot place the spheres at this volume fraction");
  init_velocities(s);
  return s;
}

}  // namespace roughgas::engine
