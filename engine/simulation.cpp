// The public face of the engine: a Simulation is an event loop over one replica's state.
// The parts, one header each: engine/random.hpp (random streams), engine/cell_grid.hpp (the
// cell grid), engine/state.hpp (particle records and the state), engine/initial_state.hpp
// (placement and initial velocities), engine/checkpoint.hpp (save and load) and
// engine/event_loop.hpp (prediction, events, kicks, re-basing, renumbering, prefetching).
#include "engine/simulation.hpp"

#include <algorithm>
#include <cmath>
#include <utility>

#include "engine/checkpoint.hpp"
#include "engine/event_loop.hpp"
#include "engine/initial_state.hpp"
#include "engine/periodic.hpp"

namespace roughgas::engine {

struct Simulation::Impl {
  EventLoop loop;
  // vx()/vy() are spans; filled from the particle records on demand (sampling instants only).
  mutable std::vector<double> vx_out, vy_out;

  explicit Impl(EventLoop l) : loop(std::move(l)) {}
  const State& state() const { return loop.state(); }
};

namespace {
State checked_initial_state(const Model& model, std::uint64_t seed, std::uint64_t stream,
                            const std::atomic<bool>* stop) {
  validate(model);
  return initial_state(model, seed, stream, stop);
}
}  // namespace

Simulation::Simulation(const Model& model, std::uint64_t seed, std::uint64_t stream,
                       const std::atomic<bool>* stop)
    : impl_(std::make_unique<Impl>(
          EventLoop::start(checked_initial_state(model, seed, stream, stop)))) {}

MemoryEstimate estimate_memory(const Model& m) {
  const auto n = static_cast<std::size_t>(m.N);
  CellGrid grid;
  grid.setup(m.box_length(), m.N);  // sizes only: nothing is allocated
  const std::size_t cells = grid.ncells();
  const std::size_t per_particle = sizeof(Particle) + (m.has_rotation() ? sizeof(double) : 0) +
                                   (m.tc > 0.0 ? sizeof(double) : 0);
  MemoryEstimate e;
  // The particle records, spins, TC clocks, the cell lists, velocity-kick scratch, the
  // vx()/vy() copies made at sampling instants, and the calendar (about two entries of 16
  // bytes per particle in 256-byte chunks plus its scratch: measured 40-60 bytes per
  // particle, 64 taken), its buckets and this object.
  e.resident = n * per_particle;
  e.resident += cells * (static_cast<std::size_t>(grid.K) * sizeof(std::int32_t) + 1);
  if (m.translational) e.resident += 2 * n * sizeof(double);
  e.resident += 2 * n * sizeof(double);
  e.resident += 64 * n + 1024 * 272 + (64u << 10);
  // At each re-basing: the current events, and when renumbering (large N) the new order, the
  // cell offsets and a copy of the largest array being permuted.
  e.transient = n * sizeof(Event);
  if (renumbers_by_cell(m.N)) e.resident += n * sizeof(std::int32_t);  // stable ids (State::id)
  if (renumbers_by_cell(m.N))
    e.transient += n * (sizeof(std::int32_t) + sizeof(Particle)) + 4 * (cells + 1);
  // A checkpoint: the arrays and one event per particle, plus a little framing.
  e.checkpoint = n * (per_particle + sizeof(Event)) + 4096;
  if (renumbers_by_cell(m.N)) e.checkpoint += n * sizeof(std::int32_t);
  return e;
}

std::size_t estimated_state_bytes(const Model& m) {
  return estimate_memory(m).peak();
}

Simulation::Simulation(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
Simulation::~Simulation() = default;
Simulation::Simulation(Simulation&&) noexcept = default;
Simulation& Simulation::operator=(Simulation&&) noexcept = default;

AdvanceStatus Simulation::advance(double t_end, std::uint64_t collision_limit,
                                  std::uint64_t work_limit) {
  return impl_->loop.advance(t_end, collision_limit, work_limit);
}

double Simulation::time() const {
  return impl_->state().time_abs;
}
const Counters& Simulation::counters() const {
  return impl_->state().counters;
}
const Model& Simulation::model() const {
  return impl_->state().model;
}
// Copies out of the particle records (O(N); meant for sampling instants). The span stays
// valid until the next call or advance.
std::span<const double> Simulation::vx() const {
  const State& s = impl_->state();
  auto& out = impl_->vx_out;
  out.resize(s.p.size());
  for (std::size_t k = 0; k < s.p.size(); ++k) out[k] = s.p[k].vx;
  return out;
}
std::span<const double> Simulation::vy() const {
  const State& s = impl_->state();
  auto& out = impl_->vy_out;
  out.resize(s.p.size());
  for (std::size_t k = 0; k < s.p.size(); ++k) out[k] = s.p[k].vy;
  return out;
}
std::span<const double> Simulation::omega() const {
  return impl_->state().omega;
}
double Simulation::T_tr() const {
  return impl_->state().T_tr();
}

double Simulation::T_rot() const {
  const State& st = impl_->state();
  double s = 0;
  for (double o : st.omega) s += o * o;
  return st.model.q * s / st.N;
}

double Simulation::kinetic_energy() const {
  return impl_->state().N * (T_tr() + 0.5 * T_rot());
}

void Simulation::snapshot(Snapshot& out) const {
  const State& s = impl_->state();
  const double L = s.grid.L;
  out.time = s.time_abs;
  out.box = L;
  const auto n = static_cast<std::size_t>(s.N);
  out.x.resize(n);
  out.y.resize(n);
  for (std::size_t k = 0; k < n; ++k) {
    const Particle& q = s.p[k];
    out.x[k] = wrap_position(q.x + q.vx * (s.now - q.t), L);
    out.y[k] = wrap_position(q.y + q.vy * (s.now - q.t), L);
  }
  out.vx.resize(n);
  out.vy.resize(n);
  for (std::size_t k = 0; k < n; ++k) {
    out.vx[k] = s.p[k].vx;
    out.vy[k] = s.p[k].vy;
  }
  out.omega = s.omega;
  out.id.resize(n);
  for (std::size_t k = 0; k < n; ++k)
    out.id[k] = s.id.empty() ? static_cast<std::int32_t>(k) : s.id[k];
  out.ux.clear();
  out.uy.clear();
  if (!s.image.empty()) {
    out.ux.resize(n);
    out.uy.resize(n);
    for (std::size_t k = 0; k < n; ++k) {
      const Particle& q = s.p[k];
      out.ux[k] = q.x + q.vx * (s.now - q.t) + L * s.image[k].x;
      out.uy[k] = q.y + q.vy * (s.now - q.t) + L * s.image[k].y;
    }
  }
}

void Simulation::track_images() {
  impl_->loop.track_images();
}
bool Simulation::tracks_images() const {
  return !impl_->state().image.empty();
}

void Simulation::log_collisions(CollisionLog* log) {
  impl_->loop.log_collisions(log);
}

double Simulation::min_gap() const {
  const State& s = impl_->state();
  double g = kInf;
  for (int i = 0; i < s.N; ++i) g = std::min(g, s.gap_of(i));
  return g;
}

EngineStats Simulation::stats() const {
  const State& s = impl_->state();
  EngineStats e;
  e.events = s.events;
  e.stale_events = s.stale;
  e.superseded_entries = s.superseded;
  e.rebases = s.rebases;
  e.renumbers = s.renumbers;
  e.E_tr = s.E_tr;
  e.E_rot = s.E_rot;
  auto b = [](const auto& v) { return v.capacity() * sizeof(v[0]); };
  e.state_bytes = impl_->loop.bytes() + b(impl_->vx_out) + b(impl_->vy_out) +
                  (sizeof(Impl) - sizeof(EventLoop));
  e.cells = static_cast<std::uint64_t>(s.grid.nc) * static_cast<std::uint64_t>(s.grid.nc);
  return e;
}

void Simulation::save(std::vector<std::byte>& out) const {
  save_checkpoint(impl_->state(), out);
}

Simulation Simulation::load(std::span<const std::byte> in) {
  return Simulation(std::make_unique<Impl>(EventLoop::resume(load_checkpoint(in))));
}

}  // namespace roughgas::engine
