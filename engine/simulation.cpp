// Event-driven engine: cell grid with crossing events, one current event per particle in a
// calendar queue, lazily advanced particles, clock re-basing, and an event loop
// instantiated once per combination of effects.
#include "engine/simulation.hpp"

#include <Random123/philox.h>
#include <emmintrin.h>
#include <gsl/gsl_randist.h>
#include <gsl/gsl_rng.h>
#include <Random123/uniform.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <limits>
#include <stdexcept>
#include <string>

#include "engine/collision_rule.hpp"
#include "engine/event_calendar.hpp"
#include "engine/prefetch.hpp"

// Renumber particles by cell at each re-basing from this N on (measured: see the bench).
#ifndef ROUGHGAS_RENUMBER_MIN_N
#define ROUGHGAS_RENUMBER_MIN_N 20000
#endif

// Prefetch along the calendar from this N on (below it, everything is in cache and the
// prefetching costs more than it saves; measured: README, Performance).
#ifndef ROUGHGAS_PREFETCH_MIN_N
#define ROUGHGAS_PREFETCH_MIN_N 65000
#endif

namespace roughgas::engine {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kNever = -1e300;             // "last collision" of a particle that never collided
constexpr std::uint64_t kGuardWindow = 1000;  // collisions per collapse-guard window
constexpr double kGuardFraction = 1e-9;       // of the mean free time
constexpr double kCellSide = 2.4;             // target cell side (see setup_geometry)

// Event codes (>= 0: collision partner).
constexpr std::int32_t kCrossXp = -1, kCrossXm = -2, kCrossYp = -3, kCrossYm = -4, kNone = -5;

// Calendar tag: the particle's collision count (low 29 bits; entries never outlive 2^28
// events, see rebase_every) and the kind: 0 a collision (the partner is in the particle's
// record), 1..4 the crossing codes negated.
constexpr unsigned kKindBits = 3;
constexpr std::uint32_t kKindMask = (1u << kKindBits) - 1, kCountMask = (1u << 29) - 1;
constexpr std::uint32_t tag_of(std::uint32_t count, std::int32_t code) {
  return (count & kCountMask) << kKindBits | (code >= 0 ? 0u : static_cast<std::uint32_t>(-code));
}

// Random streams: counter = {index, sub-index, purpose, 0}, key = {seed, stream}.
enum Purpose : std::uint64_t { kPosition = 1, kVelocity = 2, kSpin = 3, kRotKick = 4, kTrKick = 5 };

using Philox = r123::Philox4x64;

// The hot state of one particle in one cache line: a prediction reads a candidate's
// position, velocity and clock together (one miss instead of five at large N), and the
// owner's best collision candidate so a cell crossing can keep it (see Impl::cross).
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

// Gaussian deviates: GSL's ziggurat (one 32-bit word per deviate almost always, no log or
// sincos) fed by a Philox stream. Spin kicks draw N deviates per kick, which made Box-Muller
// the largest single cost of strongly driven scenes. The gsl_rng is a view on this object
// (no allocation); the stream is fixed by (seed, stream, purpose, index).
struct PhiloxWords {
  Philox::key_type key;
  std::uint64_t purpose, index;
  std::uint64_t block = 0;
  std::array<std::uint32_t, 8> buf{};
  int left = 0;
  std::uint32_t next() {
    if (left == 0) {
      const Philox::ctr_type c = {{block++, index, purpose, 0}};
      const auto r = Philox()(c, key);
      for (std::size_t k = 0; k < 4; ++k) {
        buf[2 * k] = static_cast<std::uint32_t>(r[k]);
        buf[2 * k + 1] = static_cast<std::uint32_t>(r[k] >> 32);
      }
      left = 8;
    }
    return buf[static_cast<std::size_t>(8 - left--)];
  }
};

unsigned long philox_get(void* state) {
  return static_cast<PhiloxWords*>(state)->next();
}
double philox_get_double(void* state) {
  return static_cast<PhiloxWords*>(state)->next() * 0x1p-32;  // [0, 1)
}
void philox_set(void*, unsigned long) {}  // keyed at construction, never reseeded
const gsl_rng_type kPhiloxRng = {"roughgas-philox4x64-32", 0xffffffffUL, 0,
                                 sizeof(PhiloxWords),      &philox_set,  &philox_get,
                                 &philox_get_double};

struct Normals {
  PhiloxWords words;
  gsl_rng rng;
  Normals(Philox::key_type key, std::uint64_t purpose, std::uint64_t index)
      : words{key, purpose, index}, rng{&kPhiloxRng, &words} {}
  Normals(const Normals&) = delete;  // rng points into this object
  Normals& operator=(const Normals&) = delete;
  double next() { return gsl_ran_gaussian_ziggurat(&rng, 1.0); }
};

struct Uniforms {
  Philox::key_type key;
  std::uint64_t purpose, index;
  std::uint64_t block = 0;
  std::array<std::uint64_t, 4> buf{};
  int left = 0;
  double next() {
    if (left == 0) {
      const Philox::ctr_type c = {{block++, index, purpose, 0}};
      const auto r = Philox()(c, key);
      buf = {r[0], r[1], r[2], r[3]};
      left = 4;
    }
    return r123::u01<double>(buf[static_cast<std::size_t>(4 - left--)]);
  }
};

inline void kahan_add(double& sum, double& comp, double v) {
  const double y = v - comp;
  const double t = sum + y;
  comp = (t - sum) - y;
  sum = t;
}

double henderson_g(double nu) {
  return (1.0 - 7.0 * nu / 16.0) / ((1.0 - nu) * (1.0 - nu));
}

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
}

}  // namespace

struct Simulation::Impl {
  Model model;
  std::uint64_t seed = 0, stream = 0;

  // Geometry: nc x nc cells of side w >= 2 (contact only between neighbouring cells).
  double L = 0, w = 0, inv_w = 0;
  int nc = 1;
  int N = 0;

  // Effects, fixed at construction.
  bool rough = false, rot = false, tc_on = false, rot_drive = false, tr_drive = false;
  CollisionCoeffs coeff, coeff_tc;

  // Particles. Spins stay a separate array: they never enter a prediction, kicks stream
  // through them, and omega() is a span of them.
  std::vector<Particle> p;
  std::vector<double> omega;  // only when rot
  std::vector<double> tlast;  // only when tc_on
  // vx()/vy() are spans; filled from p on demand (sampling instants only).
  mutable std::vector<double> vx_out, vy_out;
  // Cells of fixed capacity K (4 suffices when w < 2 sqrt 2): slots[c K + m], m < occ[c].
  int K = 4;
  std::vector<std::int32_t> slots;
  std::vector<std::uint8_t> occ;
  std::vector<std::int32_t> cand;      // scratch for predict(): candidate ids (9 K + 4)
  std::vector<double> cand_x, cand_y;  // and i's position minus the image shift
  std::vector<double> kick_x, kick_y;  // scratch for translational kicks

  // One current event per particle (superseded entries are skipped by their count).
  EventCalendar cal;

  // Clocks: absolute time = off_hi + off_lo + now (double-double offset, kept exactly).
  double now = 0, off_hi = 0, off_lo = 0;
  double time_abs = 0;  // what time() reports
  std::uint64_t events_since_rebase = 0, rebase_every = 0;
  bool renumber = false;
  bool pipelined = false;  // prefetch_pipeline() is on

  // Driving: next kick k/f_dr with k = kicks_done + 1.
  std::uint64_t rot_kicks = 0, tr_kicks = 0;
  double next_rot = kInf, next_tr = kInf;

  Counters counters;
  double diss_comp = 0, inj_comp = 0;
  std::uint64_t events = 0, stale = 0, superseded = 0, rebases = 0, renumbers = 0;

  // Collapse guard.
  std::uint64_t guard_n = 0;
  double guard_t0 = 0, guard_eps = 0;

  AdvanceStatus (*run)(Impl&, double, std::uint64_t) = nullptr;

  // ---------------------------------------------------------------- set-up
  void setup_geometry() {
    N = model.N;
    L = model.box_length();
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
    cand.assign(static_cast<std::size_t>(9 * K + 6), 0);
    cand_x.assign(cand.size(), 0.0);
    cand_y.assign(cand.size(), 0.0);
    inv_w = 1.0 / w;
    rough = model.r_t > -1.0;
    rot = model.has_rotation();
    tc_on = model.tc > 0.0;
    rot_drive = model.rotational.has_value();
    tr_drive = model.translational.has_value();
    coeff = CollisionCoeffs::make(model.r, model.r_t, model.q);
    coeff_tc = coeff.elastic_normal();
    rebase_every =
        std::min<std::uint64_t>(32ull * static_cast<std::uint64_t>(N) + 4096, 1ull << 28);
    renumber = N >= ROUGHGAS_RENUMBER_MIN_N;
    pipelined = N >= ROUGHGAS_PREFETCH_MIN_N && nc >= 4 && K == 4;
    cal.reset(static_cast<std::size_t>(N));
    choose_loop();
  }

  void choose_loop();

  std::uint32_t cell_of(double px, double py) const {
    const int cx = std::clamp(static_cast<int>(px * inv_w), 0, nc - 1);
    const int cy = std::clamp(static_cast<int>(py * inv_w), 0, nc - 1);
    return static_cast<std::uint32_t>(cx) | (static_cast<std::uint32_t>(cy) << 16);
  }
  std::size_t lin(std::uint32_t c) const {
    return static_cast<std::size_t>(c >> 16) * static_cast<std::size_t>(nc) + (c & 0xffffu);
  }

  std::size_t ncells() const { return static_cast<std::size_t>(nc) * static_cast<std::size_t>(nc); }
  void clear_cells() {
    slots.assign(ncells() * static_cast<std::size_t>(K), -1);
    occ.assign(ncells(), 0);
  }
  void insert_cell(std::size_t c, int i) {
    slots[c * static_cast<std::size_t>(K) + occ[c]] = i;
    ++occ[c];
  }
  void remove_cell(std::size_t c, int i) {
    std::int32_t* sl = &slots[c * static_cast<std::size_t>(K)];
    const int last = occ[c] - 1;
    int m = 0;
    while (sl[m] != i) ++m;
    sl[m] = sl[last];
    sl[last] = -1;
    occ[c] = static_cast<std::uint8_t>(last);
  }
  void rebuild_cells() {
    clear_cells();
    for (int i = 0; i < N; ++i) insert_cell(lin(p[static_cast<std::size_t>(i)].cell), i);
  }
  // Calls f(j, shift_x, shift_y) for every particle j of the 3x3 cells around cell c.
  template <class F>
  void for_neighbours(std::uint32_t c, F&& f) const {
    const int cx = static_cast<int>(c & 0xffffu), cy = static_cast<int>(c >> 16);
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

  bool overlaps_any(double px, double py) const;
  void place_random_or_lattice(bool& ok);
  bool place_lattice();
  bool place_random(std::uint64_t budget);
  void init_velocities();
  void renumber_by_cell(std::vector<Event>& events);
  // Fresh events for everyone (start, translational kicks); the calendar tunes itself to
  // them at the next top().
  void predict_all() {
    cal.clear();
    for (int i = 0; i < N; ++i) predict(i);
  }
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

  // ---------------------------------------------------------------- hot path
  void advance_particle(int i) {
    Particle& q = p[static_cast<std::size_t>(i)];
    const double dt = now - q.t;
    q.x += q.vx * dt;
    q.y += q.vy * dt;
    q.t = now;
  }

  // Time from `now` to i's next cell crossing (>= 0) and its event code.
  void crossing(const Particle& q, double& dt, std::int32_t& code) const {
    const int cx = static_cast<int>(q.cell & 0xffffu), cy = static_cast<int>(q.cell >> 16);
    double tx = kInf, ty = kInf;
    std::int32_t ex = kNone, ey = kNone;
    if (q.vx > 0) {
      tx = ((cx + 1) * w - q.x) / q.vx;
      ex = kCrossXp;
    } else if (q.vx < 0) {
      tx = (cx * w - q.x) / q.vx;
      ex = kCrossXm;
    }
    if (q.vy > 0) {
      ty = ((cy + 1) * w - q.y) / q.vy;
      ey = kCrossYp;
    } else if (q.vy < 0) {
      ty = (cy * w - q.y) / q.vy;
      ey = kCrossYm;
    }
    if (tx < ty) {
      dt = tx;
      code = ex;
    } else {
      dt = ty;
      code = ey;
    }
    dt = std::max(dt, 0.0);
  }

  // Wraps cell coordinate a into [0, nc); returns the image shift (-L, 0, L) of what it holds.
  double wrap(int& a) const {
    if (a < 0) return a += nc, -L;
    if (a >= nc) return a -= nc, L;
    return 0.0;
  }

  // Appends the particles of cell c to the candidates, with i's position (xo, yo) minus the
  // image shift. A K = 4 cell is copied whole without data-dependent branches (only occ[c]
  // of it counts): mispredicted branches, not arithmetic, dominated the prediction.
  int gather(int n, std::size_t c, double xo, double yo) {
    std::int32_t* __restrict cj = cand.data();
    double* __restrict cxo = cand_x.data();
    double* __restrict cyo = cand_y.data();
    if (K == 4) {
      // One 16-byte copy of the ids and four 16-byte stores of the offsets.
      _mm_storeu_si128(reinterpret_cast<__m128i*>(cj + n),
                       _mm_loadu_si128(reinterpret_cast<const __m128i*>(&slots[c * 4])));
      const __m128d vx2 = _mm_set1_pd(xo), vy2 = _mm_set1_pd(yo);
      _mm_storeu_pd(cxo + n, vx2);
      _mm_storeu_pd(cxo + n + 2, vx2);
      _mm_storeu_pd(cyo + n, vy2);
      _mm_storeu_pd(cyo + n + 2, vy2);
      return n + occ[c];
    }
    for (int m = 0; m < occ[c]; ++m, ++n) {
      cj[n] = slots[c * static_cast<std::size_t>(K) + m];
      cxo[n] = xo;
      cyo[n] = yo;
    }
    return n;
  }

  // Interior cells (no image shift): only the ids are gathered; earliest<false> then takes
  // i's own position for every candidate.
  int gather_ids(int n, std::size_t c) {
    _mm_storeu_si128(reinterpret_cast<__m128i*>(cand.data() + n),
                     _mm_loadu_si128(reinterpret_cast<const __m128i*>(&slots[c * 4])));
    return n + occ[c];
  }
  // True when the 3x3 cells around (cx, cy) need no wrapping and hold K = 4 slots each.
  bool interior(int cx, int cy) const {
    return K == 4 && cx >= 1 && cy >= 1 && cx + 1 < nc && cy + 1 < nc;
  }

  // Earliest collision time from `now` of particle i (at `now`) with candidates [0, n),
  // evaluated two at a time branch-free; who = -1 and best = inf when there is none.
  // Shifted = false: no candidate is a periodic image (cand_x/cand_y are not read).
  template <bool Shifted = true>
  void earliest(int i, int n, double& best_out, std::int32_t& who) {
    const Particle& q = p[static_cast<std::size_t>(i)];
    std::int32_t* __restrict cj = cand.data();
    double* __restrict cxo = cand_x.data();
    double* __restrict cyo = cand_y.data();
    // Pad to an even count with i itself (b = 0: never a collision).
    cj[n] = i;
    if constexpr (Shifted) {
      cxo[n] = q.x;
      cyo[n] = q.y;
    }
    const __m128d vxi = _mm_set1_pd(q.x), vyi = _mm_set1_pd(q.y);
    const Particle* __restrict pp = p.data();
    const __m128d vnow = _mm_set1_pd(now), vxi2 = _mm_set1_pd(q.vx), vyi2 = _mm_set1_pd(q.vy);
    const __m128d four = _mm_set1_pd(4.0), zero = _mm_setzero_pd(), inf = _mm_set1_pd(kInf);
    __m128d vbest = _mm_set_sd(kInf);
    std::int32_t what = -1;
    for (int m = 0; m < n; m += 2) {
      const std::int32_t j0 = cj[m], j1 = cj[m + 1];
      const Particle& a = pp[j0];
      const Particle& b1 = pp[j1];
      // (x, y) and (vx, vy) are adjacent in the record: two loads and a transpose each.
      const __m128d pa = _mm_load_pd(&a.x), pb = _mm_load_pd(&b1.x);
      const __m128d va = _mm_load_pd(&a.vx), vb = _mm_load_pd(&b1.vx);
      const __m128d dtj = _mm_sub_pd(vnow, _mm_loadh_pd(_mm_load_sd(&a.t), &b1.t));
      const __m128d vxj = _mm_unpacklo_pd(va, vb), vyj = _mm_unpackhi_pd(va, vb);
      const __m128d xj = _mm_add_pd(_mm_unpacklo_pd(pa, pb), _mm_mul_pd(vxj, dtj));
      const __m128d yj = _mm_add_pd(_mm_unpackhi_pd(pa, pb), _mm_mul_pd(vyj, dtj));
      const __m128d rx = _mm_sub_pd(Shifted ? _mm_loadu_pd(cxo + m) : vxi, xj);
      const __m128d ry = _mm_sub_pd(Shifted ? _mm_loadu_pd(cyo + m) : vyi, yj);
      const __m128d gx = _mm_sub_pd(vxi2, vxj), gy = _mm_sub_pd(vyi2, vyj);
      const __m128d b = _mm_add_pd(_mm_mul_pd(rx, gx), _mm_mul_pd(ry, gy));
      const __m128d cc = _mm_sub_pd(_mm_add_pd(_mm_mul_pd(rx, rx), _mm_mul_pd(ry, ry)), four);
      const __m128d g2 = _mm_add_pd(_mm_mul_pd(gx, gx), _mm_mul_pd(gy, gy));
      const __m128d disc = _mm_sub_pd(_mm_mul_pd(b, b), _mm_mul_pd(g2, cc));
      // Stable root; touching/overlapping (cc <= 0) and approaching collides now.
      const __m128d root = _mm_div_pd(cc, _mm_sub_pd(_mm_sqrt_pd(_mm_max_pd(disc, zero)), b));
      const __m128d touch = _mm_cmple_pd(cc, zero);
      const __m128d ok =
          _mm_and_pd(_mm_cmplt_pd(b, zero), _mm_or_pd(_mm_cmpgt_pd(disc, zero), touch));
      __m128d dt = _mm_andnot_pd(touch, root);  // 0 where touching
      dt = _mm_or_pd(_mm_and_pd(ok, dt), _mm_andnot_pd(ok, inf));
      const double d0 = _mm_cvtsd_f64(dt), d1 = _mm_cvtsd_f64(_mm_unpackhi_pd(dt, dt));
      what = d0 < _mm_cvtsd_f64(vbest) ? j0 : what;
      vbest = _mm_min_sd(_mm_set_sd(d0), vbest);
      what = d1 < _mm_cvtsd_f64(vbest) ? j1 : what;
      vbest = _mm_min_sd(_mm_set_sd(d1), vbest);
    }
    best_out = _mm_cvtsd_f64(vbest);
    who = what;
  }

  // Schedules i's event: its stored collision candidate or its crossing (ties: the
  // crossing); nothing when neither will ever happen.
  void schedule(int i, double dt_cross, std::int32_t code) {
    const Particle& q = p[static_cast<std::size_t>(i)];
    const double tc = now + dt_cross;
    if (q.col_t < tc) {
      cal.push(Event{q.col_t, i, tag_of(q.count, 0)});
    } else if (tc < kInf) {
      cal.push(Event{tc, i, tag_of(q.count, code)});
    }
  }

  void set_candidate(Particle& q, double dt, std::int32_t who) {
    q.col_t = now + dt;
    q.col_partner = who;
    q.col_stamp = who >= 0 ? p[static_cast<std::size_t>(who)].count : 0u;
  }

  // Earliest of i's cell crossing and its collisions with the particles of the 3x3 cells
  // around it; i must be at `now`.
  void predict(int i) {
    Particle& q = p[static_cast<std::size_t>(i)];
    double dt_cross;
    std::int32_t code;
    crossing(q, dt_cross, code);
    const int cx = static_cast<int>(q.cell & 0xffffu), cy = static_cast<int>(q.cell >> 16);
    double dt;
    std::int32_t who;
    int n = 0;
    if (interior(cx, cy)) {
      const std::size_t c0 = static_cast<std::size_t>(cy - 1) * nc + static_cast<std::size_t>(cx);
      for (int d = 0; d < 3; ++d) {
        const std::size_t c = c0 + static_cast<std::size_t>(d) * nc;
        n = gather_ids(gather_ids(gather_ids(n, c - 1), c), c + 1);
      }
      earliest<false>(i, n, dt, who);
    } else {
      int cols[3];
      double sx[3];
      for (int d = 0; d < 3; ++d) {
        cols[d] = cx + d - 1;
        sx[d] = wrap(cols[d]);
      }
      for (int d = 0; d < 3; ++d) {
        int b = cy + d - 1;
        const double yo = q.y - wrap(b);
        const std::size_t rowbase = static_cast<std::size_t>(b) * nc;
        for (int e = 0; e < 3; ++e) n = gather(n, rowbase + cols[e], q.x - sx[e], yo);
      }
      earliest(i, n, dt, who);
    }
    set_candidate(q, dt, who);
    schedule(i, dt_cross, code);
  }

  // A crossing changes no velocity, so i's stored best collision stays exact while its
  // partner has not collided since (every other pair it covered is re-predicted by the
  // other particle if that one's velocity changes): only the row or column of cells that
  // just became adjacent needs checking, 3 cells instead of 9. Small grids (nc < 4, where
  // images alias) and stale candidates take the full prediction.
  void cross(int i, std::int32_t what) {
    const auto k = static_cast<std::size_t>(i);
    advance_particle(i);
    Particle& q = p[k];
    const std::uint32_t c = q.cell;
    int cx = static_cast<int>(c & 0xffffu), cy = static_cast<int>(c >> 16);
    switch (what) {
      case kCrossXp:
        if (++cx == nc) cx = 0, q.x -= L;
        break;
      case kCrossXm:
        if (--cx < 0) cx = nc - 1, q.x += L;
        break;
      case kCrossYp:
        if (++cy == nc) cy = 0, q.y -= L;
        break;
      default:
        if (--cy < 0) cy = nc - 1, q.y += L;
        break;
    }
    remove_cell(lin(c), i);
    const std::uint32_t nc_ =
        static_cast<std::uint32_t>(cx) | (static_cast<std::uint32_t>(cy) << 16);
    q.cell = nc_;
    insert_cell(lin(nc_), i);
    ++counters.cell_crossings;
    const bool keep = nc >= 4 && (q.col_partner < 0 ||
                                  p[static_cast<std::size_t>(q.col_partner)].count == q.col_stamp);
    if (!keep) {
      predict(i);
      return;
    }
    double dt_cross;
    std::int32_t code;
    crossing(q, dt_cross, code);
    int n = 0;
    double dt;
    std::int32_t who;
    // The row or column of three cells just ahead of the one entered.
    const bool along_x = what == kCrossXp || what == kCrossXm;
    const int step = what == kCrossXp || what == kCrossYp ? 1 : -1;
    if (interior(cx, cy)) {  // no image shift
      const int a = along_x ? cx + step : cx, b = along_x ? cy : cy + step;
      const std::size_t mid = static_cast<std::size_t>(b) * nc + static_cast<std::size_t>(a);
      const std::size_t side = along_x ? static_cast<std::size_t>(nc) : 1;
      n = gather_ids(gather_ids(gather_ids(n, mid - side), mid), mid + side);
      earliest<false>(i, n, dt, who);
    } else {
      for (int d = -1; d <= 1; ++d) {
        int a = along_x ? cx + step : cx + d, b = along_x ? cy + d : cy + step;
        const double xo = q.x - wrap(a), yo = q.y - wrap(b);
        n = gather(n, static_cast<std::size_t>(b) * nc + static_cast<std::size_t>(a), xo, yo);
      }
      earliest(i, n, dt, who);
    }
    if (now + dt < q.col_t) set_candidate(q, dt, who);
    schedule(i, dt_cross, code);
  }

  // Latency hiding at large N, where each step of record -> cell lists -> neighbours'
  // records is a DRAM miss that needs the previous one: a software pipeline over the
  // entries ahead in calendar order, advanced once per entry popped (superseded ones
  // included), so every entry passes every stage once. Its record is fetched kAheadRecord
  // entries ahead; its cell lists and its partner's record kAheadCells ahead; its
  // neighbours' records and its partner's cell lists kAheadNeighbours ahead. Superseded
  // entries (about one in three) stop after the first stage.
  // (Measured at N = 10^6: 16/8/4 and 8/4/2 no better; a fourth stage for the partner's
  // neighbours' records costs more than it saves.)
  static constexpr std::size_t kAheadRecord = 12, kAheadCells = 6, kAheadNeighbours = 3;
  void prefetch_pipeline() const {
    if (!pipelined) return;
    const std::span<const Event> ahead = cal.ahead(kAheadRecord + 1);
    const std::size_t n = ahead.size();
    if (n > kAheadRecord) prefetch(&p[static_cast<std::size_t>(ahead[kAheadRecord].id)]);
    if (n > kAheadCells && is_current(ahead[kAheadCells])) fetch_cells(ahead[kAheadCells]);
    if (n > kAheadNeighbours && is_current(ahead[kAheadNeighbours]))
      fetch_neighbours(ahead[kAheadNeighbours]);
  }
  // The cell lists an event scans, and its partner's record.
  void fetch_cells(const Event& e) const {
    const std::int32_t what = what_of(e);
    fetch_lists(e.id, what);
    if (what >= 0) {
      prefetch(&p[static_cast<std::size_t>(what)]);
      if (rot) {
        prefetch(&omega[static_cast<std::size_t>(e.id)]);
        prefetch(&omega[static_cast<std::size_t>(what)]);
      }
    }
  }
  // The records of the particles in those cells, and the partner's cell lists.
  void fetch_neighbours(const Event& e) const {
    const std::int32_t what = what_of(e);
    for_scan_cells(e.id, what, [&](std::size_t cc) {
      for (int m = 0; m < occ[cc]; ++m) prefetch(&p[static_cast<std::size_t>(slots[cc * 4 + m])]);
    });
    if (what >= 0) fetch_lists(what, 0);  // the partner's 3x3 cells
  }
  // The cell lists of the cells an event of particle i with this code scans.
  void fetch_lists(std::int32_t i, std::int32_t code) const {
    for_scan_cells(i, code, [&](std::size_t cc) {
      prefetch(&slots[cc * 4]);
      prefetch(&occ[cc]);
    });
  }
  // The cells an event of particle i scans, as f(cell): a collision (code >= 0) the 3x3
  // cells around i; a crossing the three cells beyond the one i enters.
  template <class F>
  void for_scan_cells(std::int32_t i, std::int32_t code, F&& f) const {
    const std::uint32_t c = p[static_cast<std::size_t>(i)].cell;
    int cx = static_cast<int>(c & 0xffffu), cy = static_cast<int>(c >> 16);
    int ex = -1, ey = -1, nx = 3, ny = 3;
    switch (code) {
      case kCrossXp:
        cx += 2, ex = 0, nx = 1;
        break;
      case kCrossXm:
        cx -= 2, ex = 0, nx = 1;
        break;
      case kCrossYp:
        cy += 2, ey = 0, ny = 1;
        break;
      case kCrossYm:
        cy -= 2, ey = 0, ny = 1;
        break;
      default:
        break;
    }
    for (int d = 0; d < ny; ++d) {
      int b = cy + ey + d;
      wrap(b);
      for (int e = 0; e < nx; ++e) {
        int a = cx + ex + e;
        wrap(a);
        f(static_cast<std::size_t>(b) * nc + static_cast<std::size_t>(a));
      }
    }
  }

  template <bool Rough, bool TC>
  void collide_pair(int i, int j) {
    const auto ki = static_cast<std::size_t>(i), kj = static_cast<std::size_t>(j);
    advance_particle(i);
    advance_particle(j);
    Particle& a = p[ki];
    Particle& b = p[kj];
    double dx = a.x - b.x, dy = a.y - b.y;
    const double half = 0.5 * L;
    if (dx > half) dx -= L;
    if (dx < -half) dx += L;
    if (dy > half) dy -= L;
    if (dy < -half) dy += L;
    const double inv = 1.0 / std::sqrt(dx * dx + dy * dy);
    const double nx = dx * inv, ny = dy * inv;
    const CollisionCoeffs* cf = &coeff;
    if constexpr (TC) {
      if (now - tlast[ki] < model.tc || now - tlast[kj] < model.tc) {
        cf = &coeff_tc;
        ++counters.tc_collisions;
      }
      tlast[ki] = now;
      tlast[kj] = now;
    }
    double lost;
    if constexpr (Rough) {
      lost = collide<true>(*cf, nx, ny, a.vx, a.vy, omega[ki], b.vx, b.vy, omega[kj]);
    } else {
      double w1 = 0, w2 = 0;
      lost = collide<false>(*cf, nx, ny, a.vx, a.vy, w1, b.vx, b.vy, w2);
    }
    kahan_add(counters.dissipated, diss_comp, lost);
    ++a.count;
    ++b.count;
    ++counters.collisions;
#if defined(ROUGHGAS_CHECK_OVERLAPS) && ROUGHGAS_CHECK_OVERLAPS
    check_overlap(i);
    check_overlap(j);
#endif
    predict(i);
    predict(j);
  }

  // Minimum gap of particle i to every other particle near it, at `now`.
  double gap_of(int i) const {
    const Particle& q = p[static_cast<std::size_t>(i)];
    const double xi = q.x + q.vx * (now - q.t), yi = q.y + q.vy * (now - q.t);
    double g = kInf;
    for_neighbours(q.cell, [&](std::int32_t j, double sx, double sy) {
      if (j == i) return;
      const Particle& o = p[static_cast<std::size_t>(j)];
      const double xj = o.x + o.vx * (now - o.t) + sx;
      const double yj = o.y + o.vy * (now - o.t) + sy;
      g = std::min(g, std::hypot(xi - xj, yi - yj) - 2.0);
    });
    return g;
  }

  void check_overlap(int i) const {
    const double g = gap_of(i);
    if (g < -1e-9) {
      throw std::logic_error("engine: overlap " + std::to_string(g) + " after collision of " +
                             std::to_string(i));
    }
  }
  // ---------------------------------------------------------------- global events
  // Absolute time to the current relative frame.
  double rel(double t_abs) const {
    return (t_abs - off_hi) - off_lo;
  }
  double kick_time(std::uint64_t k, double f) const {
    return rel(static_cast<double>(k) / f);
  }
  void schedule_kicks() {
    next_rot = rot_drive ? kick_time(rot_kicks + 1, model.rotational->f_dr) : kInf;
    next_tr = tr_drive ? kick_time(tr_kicks + 1, model.translational->f_dr) : kInf;
  }

  void rot_kick() {
    Normals g{{{seed, stream}}, kRotKick, rot_kicks};
    const double s = std::sqrt(model.rotational->T_dr / model.q);
    double sum = 0;
    for (std::size_t k = 0; k < omega.size(); ++k) {
      const double o = omega[k];
      const double n = o + s * g.next();
      omega[k] = n;
      sum += n * n - o * o;
    }
    kahan_add(counters.injected, inj_comp, 0.5 * model.q * sum);
    ++rot_kicks;
    ++counters.kicks;
    next_rot = kick_time(rot_kicks + 1, model.rotational->f_dr);
  }

  void sync_all() {
    for (int i = 0; i < N; ++i) advance_particle(i);
  }

  void tr_kick() {
    sync_all();
    Normals g{{{seed, stream}}, kTrKick, tr_kicks};
    const double s = std::sqrt(model.translational->T_dr);
    auto& kx = kick_x;
    auto& ky = kick_y;
    kx.resize(static_cast<std::size_t>(N));
    ky.resize(static_cast<std::size_t>(N));
    double mx = 0, my = 0;
    for (std::size_t k = 0; k < kx.size(); ++k) {
      kx[k] = s * g.next();
      ky[k] = s * g.next();
      mx += kx[k];
      my += ky[k];
    }
    mx /= N;
    my /= N;
    double sum = 0;
    for (std::size_t k = 0; k < kx.size(); ++k) {
      Particle& q = p[k];
      const double ox = q.vx, oy = q.vy;
      q.vx += kx[k] - mx;
      q.vy += ky[k] - my;
      sum += (q.vx * q.vx - ox * ox) + (q.vy * q.vy - oy * oy);
    }
    kahan_add(counters.injected, inj_comp, 0.5 * sum);
    ++tr_kicks;
    ++counters.kicks;
    next_tr = kick_time(tr_kicks + 1, model.translational->f_dr);
    predict_all();
    refresh_guard();
  }

  double T_tr() const {
    double s = 0;
    for (const Particle& q : p) s += q.vx * q.vx + q.vy * q.vy;
    return s / (2.0 * N);
  }

  // Collapse threshold: a fraction of the current Enskog mean free time.
  void refresh_guard() {
    const double rate =
        4.0 / std::sqrt(std::numbers::pi) * model.area_fraction * henderson_g(model.area_fraction);
    const double T = T_tr();
    guard_eps = T > 0 ? kGuardFraction / (rate * std::sqrt(T)) : 0.0;
  }

  // Moves the time origin to `now` so stored times stay small; optionally renumbers.
  void rebase() {
    sync_all();
    const double d = now;
    for (Particle& q : p) {
      q.t = 0.0;
      q.col_t -= d;  // same rounding as the event times below
    }
    for (auto& v : tlast) v -= d;
    std::vector<Event> ev = current_events();
    for (Event& e : ev) e.t -= d;
    // off += d exactly, as a double-double (two-sum).
    const double s = off_hi + d;
    const double bp = s - off_hi;
    const double err = (off_hi - (s - bp)) + (d - bp);
    off_hi = s;
    off_lo += err;
    const double s2 = off_hi + off_lo;
    off_lo -= s2 - off_hi;
    off_hi = s2;
    guard_t0 -= d;
    now = 0.0;
    schedule_kicks();
    refresh_guard();
    events_since_rebase = 0;
    ++rebases;
    if (renumber) renumber_by_cell(ev);
    cal.rebuild(ev);
  }

  std::size_t bytes() const {
    auto b = [](const auto& v) { return v.capacity() * sizeof(v[0]); };
    return b(p) + b(omega) + b(tlast) + b(vx_out) + b(vy_out) + b(slots) + b(occ) + b(cand) +
           b(cand_x) + b(cand_y) + b(kick_x) + b(kick_y) + cal.bytes() + sizeof(*this);
  }
};

// ------------------------------------------------------------------ the event loop
template <bool Rough, bool TC, bool RotDrive, bool TrDrive>
AdvanceStatus run_loop(Simulation::Impl& s, double t_end_abs, std::uint64_t limit) {
  constexpr bool kDriven = RotDrive || TrDrive;
  double t_end = s.rel(t_end_abs);
  for (;;) {
    const Event* next = s.cal.top();
    const double t_next = next ? next->t : kInf;
    if constexpr (kDriven) {
      const double tk = std::min(s.next_rot, s.next_tr);
      if (tk <= t_next) {
        if (!(tk < t_end)) break;
        s.now = tk;
        if (RotDrive && s.next_rot == tk) s.rot_kick();
        if (TrDrive && s.next_tr == tk) s.tr_kick();
        continue;
      }
    }
    if (!(t_next < t_end)) break;
    const Event top = *next;
    s.cal.pop();
    s.prefetch_pipeline();
    if (!s.is_current(top)) {  // superseded by a later prediction of the same particle
      ++s.superseded;
      continue;
    }
    s.now = top.t;
    ++s.events;
    const int i = top.id;
    const std::int32_t what = s.what_of(top);
    if (what >= 0) {
      if (s.p[static_cast<std::size_t>(what)].count != s.p[static_cast<std::size_t>(i)].col_stamp) {
        ++s.stale;
        s.advance_particle(i);
        s.predict(i);
      } else {
        s.template collide_pair<Rough, TC>(i, what);
        if (++s.guard_n == kGuardWindow) {
          const bool stuck = s.now - s.guard_t0 <= s.guard_eps;
          s.guard_n = 0;
          s.guard_t0 = s.now;
          if (stuck) return AdvanceStatus::collapse;
        }
        if (++s.events_since_rebase >= s.rebase_every) {
          s.rebase();
          t_end = s.rel(t_end_abs);
        }
        if (s.counters.collisions >= limit) return AdvanceStatus::collision_limit;
        continue;
      }
    } else {
      s.cross(i, what);
    }
    if (++s.events_since_rebase >= s.rebase_every) {
      s.rebase();
      t_end = s.rel(t_end_abs);
    }
  }
  return AdvanceStatus::reached_time;
}

void Simulation::Impl::choose_loop() {
  using Fn = AdvanceStatus (*)(Impl&, double, std::uint64_t);
  static constexpr Fn table[16] = {
      run_loop<false, false, false, false>, run_loop<false, false, false, true>,
      run_loop<false, false, true, false>,  run_loop<false, false, true, true>,
      run_loop<false, true, false, false>,  run_loop<false, true, false, true>,
      run_loop<false, true, true, false>,   run_loop<false, true, true, true>,
      run_loop<true, false, false, false>,  run_loop<true, false, false, true>,
      run_loop<true, false, true, false>,   run_loop<true, false, true, true>,
      run_loop<true, true, false, false>,   run_loop<true, true, false, true>,
      run_loop<true, true, true, false>,    run_loop<true, true, true, true>,
  };
  run = table[(rough ? 8 : 0) + (tc_on ? 4 : 0) + (rot_drive ? 2 : 0) + (tr_drive ? 1 : 0)];
}

// ------------------------------------------------------------------ initial state
bool Simulation::Impl::overlaps_any(double px, double py) const {
  bool hit = false;
  for_neighbours(cell_of(px, py), [&](std::int32_t j, double sx, double sy) {
    const double ddx = px - (p[static_cast<std::size_t>(j)].x + sx);
    const double ddy = py - (p[static_cast<std::size_t>(j)].y + sy);
    hit |= ddx * ddx + ddy * ddy < 4.0 * (1.0 + 1e-12);
  });
  return hit;
}

bool Simulation::Impl::place_random(std::uint64_t budget) {
  clear_cells();
  Uniforms u{{{seed, stream}}, kPosition, 0};
  std::uint64_t tries = 0;
  for (int i = 0; i < N; ++i) {
    for (;;) {
      if (++tries > budget) return false;
      const double px = std::min(u.next() * L, std::nextafter(L, 0.0));
      const double py = std::min(u.next() * L, std::nextafter(L, 0.0));
      if (overlaps_any(px, py)) continue;
      const auto k = static_cast<std::size_t>(i);
      p[k].x = px;
      p[k].y = py;
      p[k].cell = cell_of(px, py);
      insert_cell(lin(p[k].cell), i);
      break;
    }
  }
  return true;
}

bool Simulation::Impl::place_lattice() {
  // Hexagonal-like lattice of nx x ny sites (ny even keeps the row shift periodic).
  int best_nx = 0, best_ny = 0;
  double best_d = 0;
  for (int ny = 1; ny <= 2 * N + 2; ++ny) {
    const int nx = (N + ny - 1) / ny;
    const double dx = L / nx, dy = L / ny;
    // Nearest sites: same row (dx), adjacent rows (diagonal when shifted), rows two apart
    // (2 dy), periodic images (L).
    double d = std::min(dx, L);
    if (ny % 2 == 0) {
      d = std::min(d, std::hypot(0.5 * dx, dy));
      if (ny >= 4) d = std::min(d, 2.0 * dy);
    } else if (ny >= 3) {
      d = std::min(d, dy);  // odd: rows are not shifted
    }
    if (d > best_d) best_d = d, best_nx = nx, best_ny = ny;
  }
  if (best_d < 2.0 * (1.0 + 1e-9)) return false;
  const double dx = L / best_nx, dy = L / best_ny;
  const bool shift_rows = best_ny % 2 == 0;
  for (int i = 0; i < N; ++i) {
    const int row = i / best_nx, col = i % best_nx;
    const auto k = static_cast<std::size_t>(i);
    p[k].x = (col + 0.25 + (shift_rows && row % 2 ? 0.5 : 0.0)) * dx;
    p[k].y = (row + 0.5) * dy;
    p[k].cell = cell_of(p[k].x, p[k].y);
  }
  rebuild_cells();
  return true;
}

void Simulation::Impl::place_random_or_lattice(bool& ok) {
  const auto n = static_cast<std::uint64_t>(N);
  ok = (model.area_fraction <= 0.5 && place_random(1000 * n + 10000)) || place_lattice() ||
       place_random(100000 * n + 100000);
}

void Simulation::Impl::init_velocities() {
  Normals g{{{seed, stream}}, kVelocity, 0};
  double mx = 0, my = 0;
  const double s = std::sqrt(model.T_tr0);
  for (int i = 0; i < N; ++i) {
    const auto k = static_cast<std::size_t>(i);
    p[k].vx = s * g.next();
    p[k].vy = s * g.next();
    mx += p[k].vx;
    my += p[k].vy;
  }
  mx /= N;
  my /= N;
  for (Particle& q : p) {
    q.vx -= mx;
    q.vy -= my;
  }
  const double T = T_tr();
  if (T > 0) {
    const double f = std::sqrt(model.T_tr0 / T);
    for (Particle& q : p) {
      q.vx *= f;
      q.vy *= f;
    }
  }
  if (rot) {
    Normals h{{{seed, stream}}, kSpin, 0};
    const double so = std::sqrt(model.T_rot0 / model.q);
    double sum = 0;
    for (auto& o : omega) {
      o = so * h.next();
      sum += o * o;
    }
    const double Tr = model.q * sum / N;
    if (Tr > 0) {
      const double f = std::sqrt(model.T_rot0 / Tr);
      for (auto& o : omega) o *= f;
    }
  }
}

// Sorts particles by cell (row-major) so neighbours are close in memory. Call with all
// particles synchronised; `events` (the current ones) and counters follow their particles.
void Simulation::Impl::renumber_by_cell(std::vector<Event>& events) {
  const std::size_t nn = static_cast<std::size_t>(N);
  const std::size_t ncell = ncells();
  std::vector<std::int32_t> start(ncell + 1, 0);
  for (std::size_t k = 0; k < nn; ++k) ++start[lin(p[k].cell) + 1];
  for (std::size_t c = 0; c < ncell; ++c) start[c + 1] += start[c];
  std::vector<std::int32_t> new_of(nn);
  for (std::size_t k = 0; k < nn; ++k) new_of[k] = start[lin(p[k].cell)]++;
  auto permute = [&](auto& v) {
    if (v.empty()) return;
    auto tmp = v;
    for (std::size_t k = 0; k < nn; ++k) v[static_cast<std::size_t>(new_of[k])] = tmp[k];
  };
  for (Particle& q : p)
    if (q.col_partner >= 0) q.col_partner = new_of[static_cast<std::size_t>(q.col_partner)];
  permute(p);
  permute(omega);
  permute(tlast);
  for (Event& e : events) e.id = new_of[static_cast<std::size_t>(e.id)];
  rebuild_cells();
  ++renumbers;
}

// ------------------------------------------------------------------ checkpoint format
namespace {

constexpr char kMagic[8] = {'R', 'G', 'A', 'S', 'E', 'N', 'G', '1'};
constexpr std::uint32_t kVersion = 3;  // 3: current events only (calendar queue)

std::uint64_t fnv1a(const std::byte* p, std::size_t n) {
  std::uint64_t h = 1469598103934665603ull;
  for (std::size_t k = 0; k < n; ++k) {
    h ^= static_cast<std::uint64_t>(p[k]);
    h *= 1099511628211ull;
  }
  return h;
}

struct Writer {
  std::vector<std::byte>& out;
  void raw(const void* p, std::size_t n) {
    if (n == 0) return;
    const auto* b = static_cast<const std::byte*>(p);
    out.insert(out.end(), b, b + n);
  }
  template <class T>
  void pod(const T& v) {
    raw(&v, sizeof(T));
  }
  template <class T>
  void vec(const std::vector<T>& v) {
    span(std::span<const T>(v));
  }
  template <class T>
  void span(std::span<const T> v) {
    pod(static_cast<std::uint64_t>(v.size()));
    raw(v.data(), v.size() * sizeof(T));
  }
};

struct Reader {
  std::span<const std::byte> in;
  std::size_t at = 0;
  void raw(void* p, std::size_t n) {
    if (n > in.size() - at) throw std::runtime_error("checkpoint: truncated");
    if (n == 0) return;  // empty arrays: memcpy must not see their null data()
    std::memcpy(p, in.data() + at, n);
    at += n;
  }
  template <class T>
  T pod() {
    T v;
    raw(&v, sizeof(T));
    return v;
  }
  template <class T>
  void vec_upto(std::vector<T>& v, std::size_t most) {
    const auto n = pod<std::uint64_t>();
    if (n > most) throw std::runtime_error("checkpoint: array size mismatch");
    v.resize(n);
    raw(v.data(), n * sizeof(T));
  }
  template <class T>
  void vec(std::vector<T>& v, std::size_t expect) {
    const auto n = pod<std::uint64_t>();
    if (n != expect) throw std::runtime_error("checkpoint: array size mismatch");
    v.resize(n);
    raw(v.data(), n * sizeof(T));
  }
};

void write_driving(Writer& w, const std::optional<Driving>& d) {
  w.pod(static_cast<std::uint8_t>(d.has_value()));
  w.pod(d ? d->f_dr : 0.0);
  w.pod(d ? d->T_dr : 0.0);
}
std::optional<Driving> read_driving(Reader& r) {
  const auto has = r.pod<std::uint8_t>();
  Driving d;
  d.f_dr = r.pod<double>();
  d.T_dr = r.pod<double>();
  if (has > 1) throw std::runtime_error("checkpoint: bad flag");
  return has ? std::optional<Driving>(d) : std::nullopt;
}

}  // namespace

// ------------------------------------------------------------------ public API
Simulation::Simulation(const Model& model, std::uint64_t seed, std::uint64_t stream)
    : impl_(std::make_unique<Impl>()) {
  validate(model);
  Impl& s = *impl_;
  s.model = model;
  s.seed = seed;
  s.stream = stream;
  s.setup_geometry();
  const auto n = static_cast<std::size_t>(s.N);
  s.p.assign(n, Particle{0.0, 0.0, 0.0, 0.0, 0.0, kInf, 0u, 0u, -1, 0u});
  if (s.rot) s.omega.assign(n, 0.0);
  if (s.tc_on) s.tlast.assign(n, kNever);
  bool ok = false;
  s.place_random_or_lattice(ok);
  if (!ok) throw std::invalid_argument("engine: cannot place the disks at this area fraction");
  s.init_velocities();
  std::vector<Event> none;
  s.renumber_by_cell(none);
  s.renumbers = 0;
  s.predict_all();
  s.schedule_kicks();
  s.refresh_guard();
}

Simulation::Simulation(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
Simulation::~Simulation() = default;
Simulation::Simulation(Simulation&&) noexcept = default;
Simulation& Simulation::operator=(Simulation&&) noexcept = default;

AdvanceStatus Simulation::advance(double t_end, std::uint64_t collision_limit) {
  Impl& s = *impl_;
  if (s.counters.collisions >= collision_limit) return AdvanceStatus::collision_limit;
  if (!(t_end > s.time_abs)) return AdvanceStatus::reached_time;
  const AdvanceStatus st = s.run(s, t_end, collision_limit);
  if (st == AdvanceStatus::reached_time) {
    s.now = std::max(s.now, s.rel(t_end));
    s.time_abs = t_end;
  } else {
    s.time_abs = s.off_hi + (s.off_lo + s.now);
  }
  return st;
}

double Simulation::time() const {
  return impl_->time_abs;
}
const Counters& Simulation::counters() const {
  return impl_->counters;
}
const Model& Simulation::model() const {
  return impl_->model;
}
// Copies out of the particle records (O(N); meant for sampling instants). The span stays
// valid until the next call or advance.
std::span<const double> Simulation::vx() const {
  const Impl& s = *impl_;
  s.vx_out.resize(s.p.size());
  for (std::size_t k = 0; k < s.p.size(); ++k) s.vx_out[k] = s.p[k].vx;
  return s.vx_out;
}
std::span<const double> Simulation::vy() const {
  const Impl& s = *impl_;
  s.vy_out.resize(s.p.size());
  for (std::size_t k = 0; k < s.p.size(); ++k) s.vy_out[k] = s.p[k].vy;
  return s.vy_out;
}
std::span<const double> Simulation::omega() const {
  return impl_->omega;
}
double Simulation::T_tr() const {
  return impl_->T_tr();
}

double Simulation::T_rot() const {
  double s = 0;
  for (double o : impl_->omega) s += o * o;
  return impl_->model.q * s / impl_->N;
}

double Simulation::kinetic_energy() const {
  return impl_->N * (T_tr() + 0.5 * T_rot());
}

void Simulation::snapshot(Snapshot& out) const {
  const Impl& s = *impl_;
  out.time = s.time_abs;
  out.box = s.L;
  const auto n = static_cast<std::size_t>(s.N);
  out.x.resize(n);
  out.y.resize(n);
  for (std::size_t k = 0; k < n; ++k) {
    const Particle& q = s.p[k];
    double px = q.x + q.vx * (s.now - q.t);
    double py = q.y + q.vy * (s.now - q.t);
    px -= s.L * std::floor(px / s.L);
    py -= s.L * std::floor(py / s.L);
    out.x[k] = px < s.L ? px : 0.0;
    out.y[k] = py < s.L ? py : 0.0;
  }
  out.vx.resize(n);
  out.vy.resize(n);
  for (std::size_t k = 0; k < n; ++k) {
    out.vx[k] = s.p[k].vx;
    out.vy[k] = s.p[k].vy;
  }
  out.omega = s.omega;
}

double Simulation::min_gap() const {
  double g = kInf;
  for (int i = 0; i < impl_->N; ++i) g = std::min(g, impl_->gap_of(i));
  return g;
}

EngineStats Simulation::stats() const {
  const Impl& s = *impl_;
  EngineStats e;
  e.events = s.events;
  e.stale_events = s.stale;
  e.superseded_entries = s.superseded;
  e.rebases = s.rebases;
  e.renumbers = s.renumbers;
  e.state_bytes = s.bytes();
  e.cells = static_cast<std::uint64_t>(s.nc) * static_cast<std::uint64_t>(s.nc);
  return e;
}

void Simulation::save(std::vector<std::byte>& out) const {
  const Impl& s = *impl_;
  std::vector<std::byte> body;
  Writer w{body};
  const Model& m = s.model;
  w.pod(m.N);
  w.pod(m.area_fraction);
  w.pod(m.q);
  w.pod(m.r);
  w.pod(m.r_t);
  w.pod(m.tc);
  write_driving(w, m.rotational);
  write_driving(w, m.translational);
  w.pod(m.T_tr0);
  w.pod(m.T_rot0);
  w.pod(s.seed);
  w.pod(s.stream);
  w.pod(s.nc);
  w.vec(s.p);
  w.vec(s.omega);
  w.vec(s.tlast);
  w.vec(s.slots);
  w.vec(s.occ);
  w.vec(s.current_events());
  for (double v : {s.now, s.off_hi, s.off_lo, s.time_abs, s.next_rot, s.next_tr, s.diss_comp,
                   s.inj_comp, s.guard_t0, s.guard_eps})
    w.pod(v);
  for (std::uint64_t v : {s.events_since_rebase, s.rot_kicks, s.tr_kicks, s.events, s.stale,
                          s.rebases, s.renumbers, s.guard_n})
    w.pod(v);
  w.pod(s.counters);

  out.clear();
  Writer h{out};
  h.raw(kMagic, sizeof kMagic);
  h.pod(kVersion);
  h.pod(static_cast<std::uint64_t>(body.size()));
  h.pod(fnv1a(body.data(), body.size()));
  h.raw(body.data(), body.size());
}

Simulation Simulation::load(std::span<const std::byte> in) {
  Reader hr{in};
  char magic[8];
  hr.raw(magic, sizeof magic);
  if (std::memcmp(magic, kMagic, sizeof magic) != 0)
    throw std::runtime_error("checkpoint: not an engine checkpoint");
  if (hr.pod<std::uint32_t>() != kVersion) throw std::runtime_error("checkpoint: unknown version");
  const auto size = hr.pod<std::uint64_t>();
  const auto sum = hr.pod<std::uint64_t>();
  if (size != in.size() - hr.at) throw std::runtime_error("checkpoint: truncated or padded");
  const auto body = in.subspan(hr.at);
  if (fnv1a(body.data(), body.size()) != sum) throw std::runtime_error("checkpoint: bad checksum");

  Reader r{body};
  Model m;
  m.N = r.pod<int>();
  m.area_fraction = r.pod<double>();
  m.q = r.pod<double>();
  m.r = r.pod<double>();
  m.r_t = r.pod<double>();
  m.tc = r.pod<double>();
  m.rotational = read_driving(r);
  m.translational = read_driving(r);
  m.T_tr0 = r.pod<double>();
  m.T_rot0 = r.pod<double>();
  try {
    validate(m);
  } catch (const std::invalid_argument& e) {
    throw std::runtime_error(std::string("checkpoint: ") + e.what());
  }
  auto impl = std::make_unique<Impl>();
  Impl& s = *impl;
  s.model = m;
  s.seed = r.pod<std::uint64_t>();
  s.stream = r.pod<std::uint64_t>();
  s.setup_geometry();
  if (r.pod<int>() != s.nc) throw std::runtime_error("checkpoint: geometry mismatch");
  const auto n = static_cast<std::size_t>(s.N);
  r.vec(s.p, n);
  r.vec(s.omega, s.rot ? n : 0);
  r.vec(s.tlast, s.tc_on ? n : 0);
  r.vec(s.slots, s.ncells() * static_cast<std::size_t>(s.K));
  r.vec(s.occ, s.ncells());
  std::vector<Event> events;
  r.vec_upto(events, n);
  for (double* v : {&s.now, &s.off_hi, &s.off_lo, &s.time_abs, &s.next_rot, &s.next_tr,
                    &s.diss_comp, &s.inj_comp, &s.guard_t0, &s.guard_eps})
    *v = r.pod<double>();
  for (std::uint64_t* v : {&s.events_since_rebase, &s.rot_kicks, &s.tr_kicks, &s.events, &s.stale,
                           &s.rebases, &s.renumbers, &s.guard_n})
    *v = r.pod<std::uint64_t>();
  s.counters = r.pod<Counters>();
  if (r.at != body.size()) throw std::runtime_error("checkpoint: trailing bytes");

  // Structural validation so a corrupt-but-checksummed file cannot cause out-of-range access.
  auto fail = [](const char* what) {
    throw std::runtime_error(std::string("checkpoint: ") + what);
  };
  const auto nn = static_cast<std::int32_t>(n);
  for (std::size_t k = 0; k < events.size(); ++k) {
    const Event& e = events[k];
    if (e.id < 0 || e.id >= nn || (k > 0 && events[k - 1].id >= e.id)) fail("bad event list");
    if ((e.tag & kKindMask) > 4 || !s.is_current(e) || !(e.t >= s.now) || !(e.t < kInf))
      fail("bad event");
    const Particle& q = s.p[static_cast<std::size_t>(e.id)];
    if ((e.tag & kKindMask) == 0 && (q.col_partner < 0 || q.col_partner == e.id || e.t != q.col_t))
      fail("bad event");
  }
  for (std::size_t k = 0; k < n; ++k) {
    const std::uint32_t c = s.p[k].cell;
    if (static_cast<int>(c & 0xffffu) >= s.nc || static_cast<int>(c >> 16) >= s.nc)
      fail("bad cell");
    if (s.p[k].col_partner < -1 || s.p[k].col_partner >= nn) fail("bad event");
  }
  std::size_t listed = 0;
  std::vector<std::uint8_t> seen(n, 0);
  for (std::size_t c = 0; c < s.ncells(); ++c) {
    if (s.occ[c] > s.K) fail("bad cell");
    for (int m = 0; m < s.K; ++m) {
      const std::int32_t j = s.slots[c * static_cast<std::size_t>(s.K) + m];
      if (m >= s.occ[c]) {
        if (j != -1) fail("bad cell");
        continue;
      }
      if (j < 0 || j >= nn || seen[static_cast<std::size_t>(j)] ||
          s.lin(s.p[static_cast<std::size_t>(j)].cell) != c)
        fail("bad cell");
      seen[static_cast<std::size_t>(j)] = 1;
      ++listed;
    }
  }
  if (listed != n) fail("bad cell list");
  s.cal.rebuild(events);
  return Simulation(std::move(impl));
}

}  // namespace roughgas::engine
