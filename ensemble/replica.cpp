#include "ensemble/replica.hpp"

#include <time.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <functional>
#include <limits>
#include <stdexcept>

#include "engine/random.hpp"
#include "serial/bytes.hpp"
#include "structure/hard_disks.hpp"

namespace roughgas {

namespace {

double thread_cpu_seconds() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

// Kick frequency of whichever driving the scene has (rotational first; 0 when undriven). Kick k
// happens at k / f.
double kick_frequency(const engine::Model& m) {
  if (m.rotational) return m.rotational->f_dr;
  if (m.translational) return m.translational->f_dr;
  return 0.0;
}

void write_moments(ByteWriter& w, const stats::Moments& m) {
  w.put(m.to_array());
}
stats::Moments read_moments(ByteReader& r) {
  return stats::Moments::from_array(r.get<decltype(stats::Moments{}.to_array())>());
}

void write_hist(ByteWriter& w, const std::optional<stats::Histogram>& h) {
  w.put<std::uint8_t>(h.has_value());
  if (!h) return;
  w.put(h->lo());
  w.put(h->hi());
  w.put<std::int32_t>(static_cast<std::int32_t>(h->bins()));
  w.put_vector(h->counts());
  w.put(h->underflow());
  w.put(h->overflow());
  w.put(h->nan());
}
std::optional<stats::Histogram> read_hist(ByteReader& r) {
  if (!r.get<std::uint8_t>()) return std::nullopt;
  const double lo = r.get<double>(), hi = r.get<double>();
  const int bins = r.get<std::int32_t>();
  if (bins < 1 || bins > 10'000'000) throw std::runtime_error("bad histogram");
  auto counts = r.get_vector<std::uint64_t>();
  const auto under = r.get<std::uint64_t>(), over = r.get<std::uint64_t>(),
             nan = r.get<std::uint64_t>();
  if (counts.size() != static_cast<std::size_t>(bins)) throw std::runtime_error("bad histogram");
  return stats::Histogram::from_counts(lo, hi, std::move(counts), under, over, nan);
}

}  // namespace

int shape_block_count(int samples) {
  return std::clamp(samples / 2, 1, kShapeBlocks);
}

double ReplicaResult::collision_rate(int N) const {
  const double span = t_end - t_begin;
  return span > 0 ? 2.0 * static_cast<double>(collisions) / (N * span) : 0.0;
}

void write_result(ByteWriter& w, const ReplicaResult& r) {
  w.put<std::int32_t>(r.index);
  w.put_string(r.status);
  w.put(r.cpu_s);
  w.put(r.collisions_total);
  w.put(r.t_begin);
  w.put(r.t_end);
  w.put(r.sample_interval);
  w.put(r.collisions);
  w.put(r.tc_collisions);
  w.put(r.injected);
  w.put(r.dissipated);
  for (const auto* m : {&r.T_tr, &r.T_rot, &r.omega_scaled, &r.v_scaled}) write_moments(w, *m);
  write_hist(w, r.h_omega);
  write_hist(w, r.h_v);
  w.put<std::int32_t>(static_cast<std::int32_t>(r.shape_blocks.size()));
  for (const auto& b : r.shape_blocks) {
    write_moments(w, b.omega_scaled);
    write_moments(w, b.v_scaled);
    write_hist(w, b.h_omega);
    write_hist(w, b.h_v);
  }
  w.put<std::int32_t>(static_cast<std::int32_t>(r.kick_cycle.size()));
  for (const auto& b : r.kick_cycle)
    for (const auto* m : {&b.T_tr, &b.T_rot, &b.omega_scaled}) write_moments(w, *m);
  w.put_vector(r.series);
  const auto& s = r.final_state;
  w.put(s.time);
  w.put(s.box);
  for (const auto* v : {&s.x, &s.y, &s.vx, &s.vy, &s.omega}) w.put_vector(*v);
  structure::write(w, r.structure);
}

ReplicaResult read_result(ByteReader& rd) {
  ReplicaResult r;
  r.index = rd.get<std::int32_t>();
  r.status = rd.get_string();
  r.cpu_s = rd.get<double>();
  r.collisions_total = rd.get<std::uint64_t>();
  r.t_begin = rd.get<double>();
  r.t_end = rd.get<double>();
  r.sample_interval = rd.get<double>();
  r.collisions = rd.get<std::uint64_t>();
  r.tc_collisions = rd.get<std::uint64_t>();
  r.injected = rd.get<double>();
  r.dissipated = rd.get<double>();
  for (auto* m : {&r.T_tr, &r.T_rot, &r.omega_scaled, &r.v_scaled}) *m = read_moments(rd);
  r.h_omega = read_hist(rd);
  r.h_v = read_hist(rd);
  const auto blocks = rd.get<std::int32_t>();
  if (blocks < 0 || blocks > kShapeBlocks) throw std::runtime_error("bad shape blocks");
  r.shape_blocks.resize(static_cast<std::size_t>(blocks));
  for (auto& b : r.shape_blocks) {
    b.omega_scaled = read_moments(rd);
    b.v_scaled = read_moments(rd);
    b.h_omega = read_hist(rd);
    b.h_v = read_hist(rd);
  }
  const auto bins = rd.get<std::int32_t>();
  if (bins != 0 && bins != kKickBins) throw std::runtime_error("bad kick cycle");
  r.kick_cycle.resize(static_cast<std::size_t>(bins));
  for (auto& b : r.kick_cycle)
    for (auto* m : {&b.T_tr, &b.T_rot, &b.omega_scaled}) *m = read_moments(rd);
  r.series = rd.get_vector<SeriesPoint>();
  auto& s = r.final_state;
  s.time = rd.get<double>();
  s.box = rd.get<double>();
  for (auto* v : {&s.x, &s.y, &s.vx, &s.vy, &s.omega}) *v = rd.get_vector<double>();
  r.structure = structure::read_structure(rd);
  return r;
}

namespace {
// When the replica being built on this thread began its preparation.
thread_local std::chrono::steady_clock::time_point t_prepare;
engine::Simulation prepare(const Scene& scene, int index, const std::atomic<bool>* stop) {
  t_prepare = std::chrono::steady_clock::now();
  if (!scene.initial_configuration.empty() && !scene.configuration)
    throw std::invalid_argument("initial.configuration " + scene.initial_configuration +
                                " was not read (a scene from JSON)");
  return engine::Simulation(scene.model, scene.run.seed, static_cast<std::uint64_t>(index), stop,
                            scene.configuration.get());
}
}  // namespace

ReplicaRun::ReplicaRun(const Scene& scene, int index, const std::atomic<bool>* stop)
    : ReplicaRun(scene, prepare(scene, index, stop), index) {
  result_.prepare_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t_prepare).count();
}

ReplicaRun::ReplicaRun(const Scene& scene, engine::Simulation sim, int index)
    : scene_(&scene), sim_(std::move(sim)) {
  result_.index = index;
  const auto& ob = scene.observe;
  const bool rotation = scene.model.has_rotation();
  const auto bins = static_cast<std::size_t>(ob.bins);
  if (ob.hist_omega && rotation) result_.h_omega.emplace(-ob.range, ob.range, bins);
  if (ob.hist_v) result_.h_v.emplace(-ob.range, ob.range, bins);
  result_.shape_blocks.resize(static_cast<std::size_t>(shape_block_count(scene.run.samples)));
  for (auto& b : result_.shape_blocks) {
    b.h_omega = result_.h_omega;
    b.h_v = result_.h_v;
  }
  if (kick_frequency(scene.model) > 0 && ob.phase == SnapshotPhase::time)
    result_.kick_cycle.resize(kKickBins);
  // Each collision counts for both partners: C collisions = 2C/N per particle.
  equilibrate_collisions_ =
      static_cast<std::uint64_t>(std::llround(scene.run.equilibrate * scene.model.N / 2.0));
}

void ReplicaRun::plan_sampling() {
  const int N = scene_->model.N;
  const double now = sim_.time();
  // Sampling interval from the collision rate seen so far; with (almost) no equilibration,
  // from the Enskog rate at the present T_tr. (A probe run on a copy of the replica would
  // double the resident memory at large N for a number that only sets the interval.)
  double rate = 0.0;
  if (cooling()) {
    // A cooling gas: the rate since t = 0 is that of a hotter past. The first interval uses
    // Enskog's at the present T_tr; each later one is planned from the rates measured
    // (plan_cooling_interval).
    const double nu = scene_->model.area_fraction;
    rate = structure::enskog_rate(nu, engine::henderson_g(nu), sim_.T_tr());
  } else if (now > 0 && sim_.counters().collisions >= static_cast<std::uint64_t>(N)) {
    rate = 2.0 * static_cast<double>(sim_.counters().collisions) / (N * now);
  } else if (scene_->model.dimension == 3) {
    rate = scene_->model.enskog_rate_of(sim_.T_tr());
  } else {
    const double nu = scene_->model.area_fraction;
    rate = structure::enskog_rate(nu, engine::henderson_g(nu), sim_.T_tr());
  }
  const int S = scene_->run.samples;
  const double span = rate > 0 ? scene_->run.sample / rate : 1.0;
  double dt = span / S;
  double t0 = now;
  period_ = 0;
  if (const double f = kick_frequency(scene_->model); f > 0) {
    // Intervals start on a kick.
    const double P = 1.0 / f;
    period_ = P;
    kick0_ = static_cast<std::int64_t>(std::ceil(now * f));
    t0 = static_cast<double>(kick0_) / f;
    if (scene_->observe.phase == SnapshotPhase::time) {
      // Intervals commensurate with the kicks: a whole number of kick periods each, or a whole
      // number m of intervals per period with m dividing S, so the S intervals cover whole
      // periods (at least 4 when S allows). Then an instant uniform in a random interval is
      // uniform over the kick phase at any f_dr / Omega, the interval means average whole
      // cycles, and no interval's phase drifts along the series (a drifting phase would show
      // the sawtooth as a trend).
      if (dt >= P) {
        dt = static_cast<double>(std::max<long long>(1, std::llround(dt / P))) * P;
      } else {
        const double want = std::min(P / dt, std::max(1.0, S / 4.0));
        int m = 1;
        for (int d = 1; d <= S; ++d)
          if (S % d == 0 && d <= std::max(1.0, S / 4.0) &&
              std::abs(std::log(d / want)) < std::abs(std::log(m / want)))
            m = d;
        dt = P / m;
      }
    } else {
      // A snapshot at a fixed phase needs a kick in every interval: whole kick periods each.
      kicks_per_interval_ = std::max<std::int64_t>(1, std::llround(dt / P));
      dt = static_cast<double>(kicks_per_interval_) * P;
      // "Right after / before" a kick: 1e-6 of the shorter of the kick period and the mean
      // free time (a collision in between is unlikely), well above the rounding of t.
      const double free = rate > 0 ? 1.0 / rate : P;
      delta_ = std::max(1e-6 * std::min(P, free), 1e-12 * (t0 + S * dt));
    }
  }
  t0_ = t0;
  dt_ = dt;
  result_.sample_interval = dt;
}

bool ReplicaRun::cooling() const {
  const auto& m = scene_->model;
  return kick_frequency(m) <= 0 && !(m.r == 1.0 && (m.r_t == 1.0 || m.r_t == -1.0));
}

double ReplicaRun::interval_begin(int k) const {
  // Cooling intervals are planned one at a time: each begins where the last one ended.
  if (cooling() && k > 0 && static_cast<std::size_t>(k) <= result_.series.size())
    return result_.series[static_cast<std::size_t>(k) - 1].t;
  return t0_ + k * dt_;
}

double ReplicaRun::interval_end(int k) const {
  if (cooling()) return interval_begin(k) + dt_;
  return t0_ + (k + 1) * dt_;
}

// Free cooling slows its collisions (Haff: the rate falls as 1/(1 + t/tau)), so equal time
// intervals from the first rate would sample far fewer collisions than run.sample asks (10-19
// instead of 30 per particle at r = 0.9). Each interval is instead planned when the last one
// closes: the collisions still owed, shared equally by the intervals left, at the rate
// extrapolated from the last two intervals (geometric: in collisions per particle Haff's rate
// decays exponentially, so equal-collision intervals have rates in geometric progression).
// Errors of one interval's plan are repaid by the next ones; only the last one's stays.
void ReplicaRun::plan_cooling_interval() {
  const int S = scene_->run.samples, k = samples_done_;
  if (k <= 0 || k >= S || result_.series.empty()) return;
  const double N = scene_->model.N;
  const double owed_total = scene_->run.sample * N / 2.0;  // collision events
  const double done = static_cast<double>(sim_.counters().collisions - start_.collisions);
  const double nominal = owed_total / S;
  const double per = std::max(0.25 * nominal, (owed_total - done) / (S - k));
  const auto rate_of = [&](std::size_t i) {  // collision events per unit time in interval i
    const double c0 =
        i == 0 ? static_cast<double>(start_.collisions) : result_.series[i - 1].collisions;
    const double t0 = i == 0 ? t0_ : result_.series[i - 1].t;
    const double dt = result_.series[i].t - t0;
    return dt > 0 ? (result_.series[i].collisions - c0) / dt : 0.0;
  };
  const std::size_t last = result_.series.size() - 1;
  double rate = rate_of(last);
  if (last >= 1) {
    const double before = rate_of(last - 1);
    if (before > 0 && rate > 0) rate *= std::clamp(rate / before, 0.5, 2.0);
  }
  if (rate > 0 && std::isfinite(rate)) dt_ = per / rate;
}

double ReplicaRun::snapshot_time(int k) const {
  engine::Uniforms u{
      engine::stream_key(scene_->run.seed, static_cast<std::uint64_t>(result_.index)),
      engine::kSnapshotPhase, static_cast<std::uint64_t>(k)};
  const double x = u.next();  // (0, 1]
  const double begin = interval_begin(k), end = interval_end(k);
  if (period_ <= 0 || scene_->observe.phase == SnapshotPhase::time)
    return begin + x * (end - begin);
  // One of the interval's kicks, at random, and the instant at the asked phase of its period.
  const std::int64_t m = kicks_per_interval_;
  const std::int64_t j =
      kick0_ + k * m + std::min<std::int64_t>(m - 1, static_cast<std::int64_t>(x * m));
  const double f = kick_frequency(scene_->model);
  const double kick = static_cast<double>(j) / f, next = static_cast<double>(j + 1) / f;
  switch (scene_->observe.phase) {
    case SnapshotPhase::after_kick:
      return std::min(kick + delta_, end);
    case SnapshotPhase::before_kick:
      return std::clamp(next - delta_, begin, end);
    default:
      return std::clamp(0.5 * (kick + next), begin, end);
  }
}

// The interval just ended at time(): its exact time averages from the energy integrals.
void ReplicaRun::close_interval() {
  const auto& c = sim_.counters();
  const double N = scene_->model.N;
  const double span = interval_end(samples_done_) - interval_begin(samples_done_);
  double Ttr = (c.E_tr_dt - prev_.E_tr_dt) / (N * span);
  double Trot = 2.0 * (c.E_rot_dt - prev_.E_rot_dt) / (N * span);
  if (scene_->model.dimension == 3) {  // 3 degrees of freedom each: T = 2 E / (3 N)
    Ttr *= 2.0 / 3.0;
    Trot /= 3.0;
  }
  result_.series.push_back({sim_.time(), Ttr, Trot, static_cast<double>(c.collisions),
                            static_cast<double>(c.tc_collisions), c.injected, c.dissipated});
  result_.T_tr.add(Ttr);
  result_.T_rot.add(Trot);
  prev_ = c;
}

// Dimension 3: every component of omega and of v pooled, each component scaled by its own
// mean and the snapshot's sigma over the three (so the finite-N kurtosis correction has
// k = 3 (N - 1) degrees of freedom, as for the 2D velocity's k = 2 (N - 1)).
void ReplicaRun::add_components_3d(KickBin* kick, ShapeBlock& block) {
  auto pool = [&](const double* const* comp, std::size_t n, bool is_omega, std::size_t stride) {
    double m[3] = {0, 0, 0}, s2 = 0;
    for (int c = 0; c < 3; ++c) {
      for (std::size_t i = 0; i < n; ++i) m[c] += comp[c][i * stride];
      m[c] /= static_cast<double>(n);
      for (std::size_t i = 0; i < n; ++i)
        s2 += (comp[c][i * stride] - m[c]) * (comp[c][i * stride] - m[c]);
    }
    const double s = std::sqrt(s2 / (3.0 * static_cast<double>(n)));
    if (!(s > 0)) return;
    for (std::size_t i = 0; i < n; ++i) {
      for (int c = 0; c < 3; ++c) {
        const double x = (comp[c][i * stride] - m[c]) / s;
        if (is_omega) {
          result_.omega_scaled.add(x);
          block.omega_scaled.add(x);
          if (kick) kick->omega_scaled.add(x);
          if (result_.h_omega) result_.h_omega->add(x), block.h_omega->add(x);
        } else {
          result_.v_scaled.add(x);
          block.v_scaled.add(x);
          if (result_.h_v) result_.h_v->add(x), block.h_v->add(x);
        }
      }
    }
  };
  const auto omega = sim_.omega();
  if (!omega.empty()) {
    const double* w[3] = {omega.data(), omega.data() + 1, omega.data() + 2};
    pool(w, omega.size() / 3, true, 3);
  }
  const auto vx = sim_.vx(), vy = sim_.vy(), vz = sim_.vz();
  const double* v[3] = {vx.data(), vy.data(), vz.data()};
  pool(v, vx.size(), false, 1);
}

// The structure observables at a sampling instant (either dimension).
void ReplicaRun::feed_structure() {
  if (result_.structure.empty()) return;
  if (result_.structure.wants_snapshot()) {
    sim_.snapshot(snap_);
  } else {
    snap_.time = sim_.time();
  }
  result_.structure.add_snapshot(snap_);
}

void ReplicaRun::take_snapshot() {
  KickBin* kick = nullptr;
  if (!result_.kick_cycle.empty()) {
    const double x = sim_.time() * kick_frequency(scene_->model);
    const double phase = x - std::floor(x);
    const auto b =
        std::min<std::size_t>(kKickBins - 1, static_cast<std::size_t>(phase * kKickBins));
    kick = &result_.kick_cycle[b];
    kick->T_tr.add(sim_.T_tr());
    kick->T_rot.add(sim_.T_rot());
  }
  // Scale each snapshot by its own mean and sigma: pooling snapshots whose temperature
  // fluctuates would inflate the kurtosis by ~3 var(T)/T^2.
  const auto B = result_.shape_blocks.size();
  auto& block = result_.shape_blocks[static_cast<std::size_t>(samples_done_) * B /
                                     static_cast<std::size_t>(scene_->run.samples)];
  if (scene_->model.dimension == 3) {
    add_components_3d(kick, block);
    feed_structure();
    return;
  }
  const auto omega = sim_.omega();
  if (!omega.empty()) {
    double m = 0, s2 = 0;
    for (double w : omega) m += w;
    m /= static_cast<double>(omega.size());
    for (double w : omega) s2 += (w - m) * (w - m);
    const double s = std::sqrt(s2 / static_cast<double>(omega.size()));
    if (s > 0) {
      for (double w : omega) {
        const double x = (w - m) / s;
        result_.omega_scaled.add(x);
        block.omega_scaled.add(x);
        if (kick) kick->omega_scaled.add(x);
        if (result_.h_omega) result_.h_omega->add(x), block.h_omega->add(x);
      }
    }
  }
  const auto vx = sim_.vx(), vy = sim_.vy();
  double mx = 0, my = 0, s2 = 0;
  for (std::size_t i = 0; i < vx.size(); ++i) mx += vx[i], my += vy[i];
  mx /= static_cast<double>(vx.size());
  my /= static_cast<double>(vy.size());
  for (std::size_t i = 0; i < vx.size(); ++i)
    s2 += (vx[i] - mx) * (vx[i] - mx) + (vy[i] - my) * (vy[i] - my);
  const double s = std::sqrt(s2 / (2.0 * static_cast<double>(vx.size())));
  if (s > 0) {
    for (std::size_t i = 0; i < vx.size(); ++i) {
      const double x = (vx[i] - mx) / s, y = (vy[i] - my) / s;
      result_.v_scaled.add(x);
      result_.v_scaled.add(y);
      block.v_scaled.add(x);
      block.v_scaled.add(y);
      if (result_.h_v) {
        result_.h_v->add(x);
        result_.h_v->add(y);
        block.h_v->add(x);
        block.h_v->add(y);
      }
    }
  }
  feed_structure();
}

// The structure observables the scene asks for, from the first sampling instant on; the
// collision rate and T_tr so far set their time and velocity scales.
void ReplicaRun::start_structure() {
  const auto& ob = scene_->observe;
  structure::Requests q;
  q.on = ob.observables;
  q.dimension = scene_->model.dimension;
  if (ob.trajectory && result_.index < ob.trajectory->replicas) {
    q.trajectory_frames = ob.trajectory->frames;
    q.trajectory_every = ob.trajectory->every;
  }
  if (!q.any()) return;
  const int N = scene_->model.N;
  const double t = sim_.time();
  const double rate = t > 0 && sim_.counters().collisions > 0
                          ? 2.0 * static_cast<double>(sim_.counters().collisions) / (N * t)
                          : scene_->run.sample / (scene_->run.samples * dt_);
  // The u_n bins scale with the scene's initial T_tr, the same in every replica (they merge).
  const double T_ref = scene_->model.T_tr0 > 0 ? scene_->model.T_tr0 : sim_.T_tr();
  result_.structure.start(q, scene_->model.box_length(), rate, T_ref, t);
  // What the registry's rows need from the engine (structure/registry.hpp).
  const unsigned needs = structure::needs_of(result_.structure.on());
  if (needs & structure::need::collision_log) sim_.log_collisions(&result_.structure.coll->log());
  if (needs & structure::need::unwrapped) sim_.track_images();
}

void ReplicaRun::finish() {
  sim_.log_collisions(nullptr);
  result_.structure.finish();
  const auto& c = sim_.counters();
  result_.collisions_total = c.collisions;
  if (samples_done_ > 0) {
    result_.t_begin = t0_;
    result_.t_end = result_.series.back().t;
    result_.collisions = c.collisions - start_.collisions;
    result_.tc_collisions = c.tc_collisions - start_.tc_collisions;
    result_.injected = c.injected - start_.injected;
    result_.dissipated = c.dissipated - start_.dissipated;
  }
  // The engine is not advanced after this: its calendar and cells are freed first.
  if (result_.index == 0 && scene_->observe.snapshot && result_.ok())
    sim_.final_snapshot(result_.final_state);
  phase_ = Phase::done;
}

bool ReplicaRun::run(const std::atomic<bool>* stop, std::atomic<std::uint64_t>* progress) {
  const double cpu0 = thread_cpu_seconds();
  const std::function<bool()> stopped = [&] {
    return stop && stop->load(std::memory_order_relaxed);
  };
  const auto pause = [&] {
    result_.cpu_s = cpu_used_ += thread_cpu_seconds() - cpu0;
    return false;
  };
  const auto report = [&] {
    if (progress) progress->store(sim_.counters().collisions, std::memory_order_relaxed);
  };
  const auto account = [&] { result_.cpu_s = cpu_used_ + (thread_cpu_seconds() - cpu0); };
  const auto collapse = [&] {
    result_.status =
        "stopped by the inelastic-collapse guard at t = " + std::to_string(sim_.time()) +
        " (turn on the TC model: collision.tc > 0); state saved as collapse-replica-" +
        std::to_string(result_.index) + ".xyz";
    sim_.snapshot(result_.final_state);
    account();
    finish();
    return true;
  };
  constexpr double inf = std::numeric_limits<double>::infinity();
  const int N = scene_->model.N;
  // The u_n log is not part of the engine's state: attach it again (after a move or a load).
  if (result_.structure.coll && phase_ == Phase::sample)
    sim_.log_collisions(&result_.structure.coll->log());

  // Every advance does bounded work (engine::kWorkChunk: milliseconds), so the stop flag is
  // seen promptly even when kicks or crossings come by the billion between collisions or
  // sampling instants; stopping between chunks does not change the trajectory.
  if (phase_ == Phase::equilibrate) {
    const std::uint64_t chunk = std::max<std::uint64_t>(5ull * N, 4096);
    while (sim_.counters().collisions < equilibrate_collisions_) {
      if (stopped()) return pause();
      const auto target = std::min(equilibrate_collisions_, sim_.counters().collisions + chunk);
      if (sim_.advance(inf, target, engine::kWorkChunk) == engine::AdvanceStatus::collapse)
        return collapse();
      report();
    }
    plan_sampling();
    phase_ = Phase::sample;
  }
  while (phase_ == Phase::sample && samples_done_ < scene_->run.samples) {
    if (stopped()) return pause();
    const int k = samples_done_;
    double target = stage_ == 0 ? t0_ : stage_ == 1 ? snapshot_time(k) : interval_end(k);
    // Lags of the time-correlation observables and trajectory frames between the sampling
    // instants.
    const double extra = stage_ == 0 ? inf : result_.structure.next_stop();
    const bool at_extra = extra < target;
    if (at_extra) target = extra;
    const auto st =
        sim_.advance(target, std::numeric_limits<std::uint64_t>::max(), engine::kWorkChunk);
    if (st == engine::AdvanceStatus::collapse) return collapse();
    if (st == engine::AdvanceStatus::work_limit) {
      report();
      continue;  // not at the instant yet
    }
    if (at_extra) {
      sim_.snapshot(snap_);
      result_.structure.at_stop(snap_);
      continue;
    }
    if (stage_ == 0) {
      start_ = prev_ = sim_.counters();
      start_structure();
      stage_ = 1;
    } else if (stage_ == 1) {
      take_snapshot();
      stage_ = 2;
    } else {
      close_interval();
      ++samples_done_;
      if (cooling()) plan_cooling_interval();
      stage_ = 1;
    }
    report();
  }
  account();
  if (phase_ != Phase::done) finish();
  return true;
}

void ReplicaRun::save(ByteWriter& w) const {
  w.put(static_cast<std::uint8_t>(phase_));
  w.put<std::int32_t>(samples_done_);
  w.put(stage_);
  w.put(t0_);
  w.put(dt_);
  w.put(delta_);
  w.put(period_);
  w.put(kick0_);
  w.put(kicks_per_interval_);
  w.put(prev_);
  w.put(equilibrate_collisions_);
  w.put(start_);
  w.put(cpu_used_);
  write_result(w, result_);
  std::vector<std::byte> sim;
  sim_.save(sim);
  w.put_bytes(sim);
}

ReplicaRun ReplicaRun::load(const Scene& scene, ByteReader& r) {
  const auto phase = r.get<std::uint8_t>();
  const auto samples_done = r.get<std::int32_t>();
  const auto stage = r.get<std::uint8_t>();
  const auto t0 = r.get<double>(), dt = r.get<double>();
  const auto delta = r.get<double>(), period = r.get<double>();
  const auto kick0 = r.get<std::int64_t>(), per = r.get<std::int64_t>();
  const auto prev = r.get<engine::Counters>();
  const auto eq = r.get<std::uint64_t>();
  const auto start = r.get<engine::Counters>();
  const auto cpu = r.get<double>();
  auto result = read_result(r);
  auto sim = engine::Simulation::load(r.get_bytes());
  if (phase > 2 || stage > 2) throw std::runtime_error("bad replica phase");
  ReplicaRun run(scene, std::move(sim), result.index);
  run.phase_ = static_cast<Phase>(phase);
  run.samples_done_ = samples_done;
  run.stage_ = stage;
  run.t0_ = t0;
  run.dt_ = dt;
  run.delta_ = delta;
  run.period_ = period;
  run.kick0_ = kick0;
  run.kicks_per_interval_ = per;
  run.prev_ = prev;
  run.equilibrate_collisions_ = eq;
  run.start_ = start;
  run.cpu_used_ = cpu;
  run.result_ = std::move(result);
  return run;
}

}  // namespace roughgas
