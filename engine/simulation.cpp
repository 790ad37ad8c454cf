// The public face of the engine: a Simulation is an event loop over one replica's state.
// The parts, one header each: engine/random.hpp (random streams), engine/cell_grid.hpp (the
// cell grid), engine/state.hpp (particle records and the state), engine/initial_state.hpp
// (placement and initial velocities), engine/checkpoint.hpp (save and load) and
// engine/event_loop.hpp (prediction, events, kicks, re-basing, renumbering, prefetching).
#include "engine/simulation.hpp"

#include <algorithm>
#include <cmath>
#include <optional>
#include <utility>

#include "engine/checkpoint.hpp"
#include "engine/event_loop.hpp"
#include "engine/initial_state.hpp"
#include "engine/periodic.hpp"

namespace roughgas::engine {

struct Simulation::Impl {
  // One of the two: disks (dimension 2) or spheres (dimension 3).
  std::optional<EventLoop> loop;
  std::optional<EventLoop3> loop3;
  // vx()/vy() are spans; filled from the particle records on demand (sampling instants only).
  mutable std::vector<double> vx_out, vy_out, vz_out;

  explicit Impl(EventLoop l) : loop(std::move(l)) {}
  explicit Impl(EventLoop3 l) : loop3(std::move(l)) {}
  const State& state() const { return loop->state(); }
  // f(loop) of the dimension's loop; f(state) through with_state.
  template <class F>
  decltype(auto) with_loop(F&& f) {
    return loop3 ? f(*loop3) : f(*loop);
  }
  template <class F>
  decltype(auto) with_state(F&& f) const {
    return loop3 ? f(loop3->state()) : f(loop->state());
  }
};

namespace {
State checked_initial_state(const Model& model, std::uint64_t seed, std::uint64_t stream,
                            const std::atomic<bool>* stop, const Configuration* start) {
  validate(model);
  if (start) return initial_state_from(model, *start, seed, stream);
  return initial_state(model, seed, stream, stop);
}
State3 checked_initial_state_3d(const Model& model, std::uint64_t seed, std::uint64_t stream,
                                const std::atomic<bool>* stop) {
  validate(model);
  return initial_state_3d(model, seed, stream, stop);
}
std::unique_ptr<Simulation::Impl> start_3d(const Model& model, std::uint64_t seed,
                                           std::uint64_t stream, const std::atomic<bool>* stop) {
  return std::make_unique<Simulation::Impl>(
      EventLoop3::start(checked_initial_state_3d(model, seed, stream, stop)));
}
}  // namespace

Simulation::Simulation(const Model& model, std::uint64_t seed, std::uint64_t stream,
                       const std::atomic<bool>* stop, const Configuration* start)
    : impl_(model.dimension == 3 ? start_3d(model, seed, stream, stop)
                                 : std::make_unique<Impl>(EventLoop::start(
                                       checked_initial_state(model, seed, stream, stop, start)))) {}

namespace {
// Spheres: the 80-byte records, 3 spin components, 16-slot cells, three velocity copies and
// kick components; calendar and re-basing as in 2D.
MemoryEstimate estimate_memory_3d(const Model& m) {
  const auto n = static_cast<std::size_t>(m.N);
  CellGrid3 grid;
  grid.setup(m.box_length(), m.N);
  const std::size_t cells = grid.ncells();
  const std::size_t per_particle = sizeof(Particle3) + (m.has_rotation() ? 3 * sizeof(double) : 0) +
                                   (m.tc > 0.0 ? sizeof(double) : 0);
  MemoryEstimate e;
  e.resident = n * per_particle;
  e.resident += cells * (static_cast<std::size_t>(grid.K) * sizeof(std::int32_t) + 4);
  if (m.translational) e.resident += 3 * n * sizeof(double);
  e.resident += 3 * n * sizeof(double);
  e.resident += 64 * n + 1024 * 272 + (64u << 10);
  e.transient = n * sizeof(Event);
  if (renumbers_by_cell(m.N)) e.resident += n * sizeof(std::int32_t);
  if (renumbers_by_cell(m.N))
    e.transient += n * (sizeof(std::int32_t) + sizeof(Particle3)) + 4 * (cells + 1);
  e.checkpoint = n * (per_particle + sizeof(Event)) + 4096;
  if (renumbers_by_cell(m.N)) e.checkpoint += n * sizeof(std::int32_t);
  return e;
}
}  // namespace

MemoryEstimate estimate_memory(const Model& m) {
  if (m.dimension == 3) return estimate_memory_3d(m);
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
  return impl_->with_loop([&](auto& l) { return l.advance(t_end, collision_limit, work_limit); });
}

double Simulation::time() const {
  return impl_->with_state([](const auto& s) { return s.time_abs; });
}
const Counters& Simulation::counters() const {
  return impl_->with_state([](const auto& s) -> const Counters& { return s.counters; });
}
const Model& Simulation::model() const {
  return impl_->with_state([](const auto& s) -> const Model& { return s.model; });
}
// Copies out of the particle records (O(N); meant for sampling instants). The span stays
// valid until the next call or advance.
std::span<const double> Simulation::vx() const {
  return impl_->with_state([&](const auto& s) -> std::span<const double> {
    auto& out = impl_->vx_out;
    out.resize(s.p.size());
    for (std::size_t k = 0; k < s.p.size(); ++k) out[k] = s.p[k].vx;
    return out;
  });
}
std::span<const double> Simulation::vy() const {
  return impl_->with_state([&](const auto& s) -> std::span<const double> {
    auto& out = impl_->vy_out;
    out.resize(s.p.size());
    for (std::size_t k = 0; k < s.p.size(); ++k) out[k] = s.p[k].vy;
    return out;
  });
}
std::span<const double> Simulation::vz() const {
  auto& out = impl_->vz_out;
  out.clear();
  if (impl_->loop3) {
    const State3& s = impl_->loop3->state();
    out.resize(s.p.size());
    for (std::size_t k = 0; k < s.p.size(); ++k) out[k] = s.p[k].vz;
  }
  return out;
}
int Simulation::dimension() const {
  return impl_->loop3 ? 3 : 2;
}
std::span<const double> Simulation::omega() const {
  return impl_->with_state([](const auto& s) -> std::span<const double> { return s.omega; });
}
double Simulation::T_tr() const {
  return impl_->with_state([](const auto& s) { return s.T_tr(); });
}

double Simulation::T_rot() const {
  return impl_->with_state([](const auto& st) {
    double s = 0;
    for (double o : st.omega) s += o * o;
    // I <omega^2> / d: the spin components per particle (1 in 2D, 3 in 3D).
    if (st.kSpin == 3) return st.model.q * s / (3.0 * st.N);
    return st.model.q * s / st.N;
  });
}

double Simulation::kinetic_energy() const {
  if (impl_->loop3) return 1.5 * impl_->loop3->state().N * (T_tr() + T_rot());
  return impl_->state().N * (T_tr() + 0.5 * T_rot());
}

namespace {

// The 3D snapshot: positions wrapped into the cube, velocities, the spin vectors (3 per
// sphere) and stable ids; no unwrapped positions yet.
void snapshot_3d(const State3& s, Snapshot& out) {
  const double L = s.grid.L;
  out.dimension = 3;
  out.time = s.time_abs;
  out.box = L;
  const auto n = static_cast<std::size_t>(s.N);
  for (auto* v : {&out.x, &out.y, &out.z, &out.vx, &out.vy, &out.vz}) v->resize(n);
  for (std::size_t k = 0; k < n; ++k) {
    const Particle3& q = s.p[k];
    const double dt = s.now - q.t;
    out.x[k] = wrap_position(q.x + q.vx * dt, L);
    out.y[k] = wrap_position(q.y + q.vy * dt, L);
    out.z[k] = wrap_position(q.z + q.vz * dt, L);
    out.vx[k] = q.vx;
    out.vy[k] = q.vy;
    out.vz[k] = q.vz;
  }
  out.omega = s.omega;
  out.id.resize(n);
  for (std::size_t k = 0; k < n; ++k)
    out.id[k] = s.id.empty() ? static_cast<std::int32_t>(k) : s.id[k];
  out.ux.clear();
  out.uy.clear();
}
template <class St>
EngineStats stats_of(const St& s, std::size_t loop_bytes, const Simulation::Impl& impl) {
  EngineStats e;
  e.events = s.events;
  e.stale_events = s.stale;
  e.superseded_entries = s.superseded;
  e.rebases = s.rebases;
  e.renumbers = s.renumbers;
  e.E_tr = s.E_tr;
  e.E_rot = s.E_rot;
  auto b = [](const auto& v) { return v.capacity() * sizeof(v[0]); };
  e.state_bytes = loop_bytes + b(impl.vx_out) + b(impl.vy_out) + b(impl.vz_out) +
                  2 * sizeof(std::vector<double>);
  e.cells = static_cast<std::uint64_t>(s.grid.nc) * static_cast<std::uint64_t>(s.grid.nc);
  if (s.kSpin == 3) e.cells *= static_cast<std::uint64_t>(s.grid.nc);
  return e;
}
}  // namespace

void Simulation::snapshot(Snapshot& out) const {
  if (impl_->loop3) {
    snapshot_3d(impl_->loop3->state(), out);
    return;
  }
  out.dimension = 2;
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

void Simulation::final_snapshot(Snapshot& out) {
  for (auto* v : {&impl_->vx_out, &impl_->vy_out, &impl_->vz_out}) *v = std::vector<double>();
  impl_->with_loop([&](auto& l) {
    auto& s = l.retire();
    std::vector<double> omega = std::move(s.omega);
    s.omega = std::vector<double>();  // snapshot() copies nothing
    snapshot(out);
    out.omega = std::move(omega);
  });
}

void Simulation::track_images() {
  impl_->with_loop([](auto& l) { l.track_images(); });
}
bool Simulation::tracks_images() const {
  return impl_->with_state([](const auto& s) { return !s.image.empty(); });
}

void Simulation::log_collisions(CollisionLog* log) {
  impl_->with_loop([&](auto& l) { l.log_collisions(log); });
}

double Simulation::min_gap() const {
  return impl_->with_state([](const auto& s) {
    double g = kInf;
    for (int i = 0; i < s.N; ++i) g = std::min(g, s.gap_of(i));
    return g;
  });
}

EngineStats Simulation::stats() const {
  if (impl_->loop3) return stats_of(impl_->loop3->state(), impl_->loop3->bytes(), *impl_);
  return stats_of(impl_->state(), impl_->loop->bytes(), *impl_);
}

void Simulation::save(std::vector<std::byte>& out) const {
  impl_->with_state([&](const auto& s) { save_checkpoint(s, out); });
}

Simulation Simulation::load(std::span<const std::byte> in) {
  if (is_checkpoint_3d(in))
    return Simulation(std::make_unique<Impl>(EventLoop3::resume(load_checkpoint_3d(in))));
  return Simulation(std::make_unique<Impl>(EventLoop::resume(load_checkpoint(in))));
}

}  // namespace roughgas::engine
