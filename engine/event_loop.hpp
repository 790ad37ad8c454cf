#pragma once
// The event loop: processes a State's events in time order. Each particle has one current
// event in the calendar, the earlier of its next cell crossing and its best collision
// candidate among the 3x3 cells around it (prediction); a collision applies the collision
// rule and re-predicts both partners, a crossing moves the particle to the next cell and
// checks only the cells that became adjacent; spin and velocity kicks happen at fixed
// instants k / f_dr. Particles are advanced lazily (each keeps its own clock), the clock is
// re-based to keep stored times small, at large N particles are renumbered by cell at each
// re-basing, and a software pipeline prefetches the records of the events ahead.
//
// The loop is compiled once per combination of effects (Effects below): an effect that is
// off costs nothing per event.
#include <array>
#include <cstddef>
#include <cstdint>
#include <span>
#include <utility>
#include <vector>

#include "engine/collision_rule.hpp"
#include "engine/model.hpp"
#include "engine/simulation.hpp"
#include "engine/state.hpp"

namespace roughgas::engine {

// The optional effects of a model, each a compile-time switch of the event loop. A new
// effect is one more enumerator (and its test in Effects::of and its use in the loop): the
// loop's instantiations are generated for every combination.
enum class Effect : unsigned {
  rough,      // tangential coupling (r_t > -1): collisions read and write spins
  tc,         // TC model: normal restitution 1 within tc of a particle's last collision
  rot_drive,  // spin kicks
  tr_drive,   // velocity kicks
  count_      // (the number of effects)
};

// A set of effects; structural, so it is the loop's template parameter.
struct Effects {
  unsigned bits = 0;

  static constexpr unsigned kCombinations = 1u << static_cast<unsigned>(Effect::count_);
  constexpr bool has(Effect e) const { return (bits >> static_cast<unsigned>(e) & 1u) != 0; }
  constexpr Effects with(Effect e, bool on = true) const {
    const unsigned b = 1u << static_cast<unsigned>(e);
    return Effects{on ? bits | b : bits & ~b};
  }
  static constexpr Effects of(const Model& m) {
    return Effects{}
        .with(Effect::rough, m.r_t > -1.0)
        .with(Effect::tc, m.tc > 0.0)
        .with(Effect::rot_drive, m.rotational.has_value())
        .with(Effect::tr_drive, m.translational.has_value());
  }
  friend constexpr bool operator==(Effects, Effects) = default;
};

// D = 2 (disks) or 3 (spheres): the geometry (records, cells, crossings, prediction, the
// collision rule's vector form, kicks) is chosen at compile time like the effects; the loop
// itself (run<E>), the calendar, kicks' schedule, re-basing, renumbering and the guard are
// shared. A member with requires(D == n) exists only in that dimension.
template <int D>
class EventLoopT {
 public:
  using S = StateT<D>;
  using P = typename S::P;
  // A fresh start (engine/initial_state.hpp): renumbers the particles by cell, predicts
  // every event and schedules the first kicks.
  static EventLoopT start(S s);
  // A restored checkpoint (engine/checkpoint.hpp): the state, calendar included, as saved.
  static EventLoopT resume(S s);

  // Processes events in time order up to t_end (absolute), or until the collision counter
  // reaches collision_limit, or until more than work_limit units of work are done (see
  // Simulation::advance).
  AdvanceStatus advance(double t_end, std::uint64_t collision_limit, std::uint64_t work_limit);

  const S& state() const { return s_; }
  // Ends the run: frees the calendar, the cell lists and the scratch arrays, and hands out the
  // state for a last look (Simulation::final_snapshot). The loop must not be advanced or
  // saved afterwards.
  S& retire();
  Effects effects() const { return fx_; }
  std::size_t bytes() const;  // memory of the state, the scratch arrays and this object
  void log_collisions(CollisionLog* log) { log_ = log; }
  // Starts counting periodic images (all zero now); part of the state from then on.
  void track_images() { s_.image.assign(static_cast<std::size_t>(s_.N), typename S::Img{}); }

 private:
  using Run = AdvanceStatus (*)(EventLoopT&, double, std::uint64_t, std::uint64_t);
  template <Effects E>
  static AdvanceStatus run(EventLoopT& l, double t_end_abs, std::uint64_t limit,
                           std::uint64_t work_limit);
  template <std::size_t... I>
  static constexpr std::array<Run, sizeof...(I)> runs(std::index_sequence<I...>);

  explicit EventLoopT(S s);

  // Prediction.
  void advance_particle(int i) requires(D == 2);
  void advance_particle(int i) requires(D == 3);
  void crossing(const P& q, double& dt, std::int32_t& code) const requires(D == 2);
  void crossing(const P& q, double& dt, std::int32_t& code) const requires(D == 3);
  int gather(int n, std::size_t c, double xo, double yo) requires(D == 2);
  int gather_ids(int n, std::size_t c) requires(D == 2);
  template <bool Shifted = true>
  void earliest(int i, int n, double& best_out, std::int32_t& who) requires(D == 2);
  void schedule(int i, double dt_cross, std::int32_t code);
  void set_candidate(P& q, double dt, std::int32_t who);
  void predict(int i) requires(D == 2);
  void predict(int i) requires(D == 3);
  void predict_all();

  // Events.
  void cross(int i, std::int32_t what) requires(D == 2);
  void cross(int i, std::int32_t what) requires(D == 3);
  template <bool Rough, bool TC>
  void collide_pair(int i, int j) requires(D == 2);
  template <bool Rough, bool TC>
  void collide_pair(int i, int j) requires(D == 3);
  void check_overlap(int i) const;
  void integrate_energy();
  void publish_energy();
  void log_collision(double un);

  // The prefetch pipeline (large N).
  void prefetch_pipeline() const requires(D == 2);
  void prefetch_pipeline() const requires(D == 3) {}
  void fetch_cells(const Event& e) const requires(D == 2);
  void fetch_neighbours(const Event& e) const requires(D == 2);
  void fetch_lists(std::int32_t i, std::int32_t code) const requires(D == 2);
  template <class F>
  void for_scan_cells(std::int32_t i, std::int32_t code, F&& f) const requires(D == 2);

  // Global events: kicks, the collapse guard, re-basing and renumbering.
  double kick_time(std::uint64_t k, double f) const;
  void schedule_kicks();
  void rot_kick();
  void tr_kick() requires(D == 2);
  void tr_kick() requires(D == 3);
  void sync_all();
  void refresh_guard() requires(D == 2);
  void refresh_guard() requires(D == 3);
  void rebase();
  void renumber_by_cell(std::vector<Event>& ev);

  // Latency hiding: how many calendar entries ahead each stage of the pipeline works.
  static constexpr std::size_t kAheadRecord = 12, kAheadCells = 6, kAheadNeighbours = 3;

  S s_;
  Effects fx_;
  Run run_ = nullptr;
  CollisionCoeffs coeff_, coeff_tc_;  // the model's rule and its TC variant
  std::uint64_t rebase_every_ = 0;    // events between re-basings
  bool renumber_ = false;             // renumber by cell at each re-basing
  bool pipelined_ = false;            // prefetch_pipeline() is on
  // Scratch: predict()'s candidates (ids, and i's position minus the image shift) and the
  // velocity kicks. In 3D cand_x_ holds the three image shifts of each candidate and
  // kick_x_ the three components of each kick.
  std::vector<std::int32_t> cand_;
  std::vector<double> cand_x_, cand_y_;
  std::vector<double> kick_x_, kick_y_;
  CollisionLog* log_ = nullptr;  // pre-collision normal velocities, when attached
};

using EventLoop = EventLoopT<2>;
using EventLoop3 = EventLoopT<3>;

}  // namespace roughgas::engine
