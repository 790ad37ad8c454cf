// The event loop (engine/event_loop.hpp). Everything the loop calls per event is defined
// here, inline, so each instantiation of run<E> compiles into one function.
#include "engine/event_loop.hpp"

#include <emmintrin.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <numbers>
#include <stdexcept>
#include <string>
#include <utility>

#include "engine/periodic.hpp"
#include "engine/prefetch.hpp"
#include "engine/random.hpp"

// Prefetch along the calendar from this N on (below it, everything is in cache and the
// prefetching costs more than it saves; measured: docs/performance.md).
#ifndef ROUGHGAS_PREFETCH_MIN_N
#define ROUGHGAS_PREFETCH_MIN_N 65000
#endif

namespace roughgas::engine {
namespace {

constexpr std::uint64_t kGuardWindow = 1000;  // collisions per collapse-guard window
constexpr double kGuardFraction = 1e-9;       // of the mean free time

inline void kahan_add(double& sum, double& comp, double v) {
  const double y = v - comp;
  const double t = sum + y;
  comp = (t - sum) - y;
  sum = t;
}

}  // namespace

// ------------------------------------------------------------------ prediction and events
template <int D>
inline void EventLoopT<D>::advance_particle(int i) requires(D == 2) {
  P& q = s_.p[static_cast<std::size_t>(i)];
  const double dt = s_.now - q.t;
  q.x += q.vx * dt;
  q.y += q.vy * dt;
  q.t = s_.now;
}

// Time from `now` to i's next cell crossing (>= 0) and its event code.
template <int D>
inline void EventLoopT<D>::crossing(const P& q, double& dt, std::int32_t& code) const
    requires(D == 2) {
  const int cx = static_cast<int>(q.cell & 0xffffu), cy = static_cast<int>(q.cell >> 16);
  double tx = kInf, ty = kInf;
  std::int32_t ex = kNone, ey = kNone;
  if (q.vx > 0) {
    tx = ((cx + 1) * s_.grid.w - q.x) / q.vx;
    ex = kCrossXp;
  } else if (q.vx < 0) {
    tx = (cx * s_.grid.w - q.x) / q.vx;
    ex = kCrossXm;
  }
  if (q.vy > 0) {
    ty = ((cy + 1) * s_.grid.w - q.y) / q.vy;
    ey = kCrossYp;
  } else if (q.vy < 0) {
    ty = (cy * s_.grid.w - q.y) / q.vy;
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

// Appends the particles of cell c to the candidates, with i's position (xo, yo) minus the
// image shift. A K = 4 cell is copied whole without data-dependent branches (only occ[c]
// of it counts): mispredicted branches, not arithmetic, dominated the prediction.
template <int D>
inline int EventLoopT<D>::gather(int n, std::size_t c, double xo, double yo) requires(D == 2) {
  std::int32_t* __restrict cj = cand_.data();
  double* __restrict cxo = cand_x_.data();
  double* __restrict cyo = cand_y_.data();
  if (s_.grid.K == 4) {
    // One 16-byte copy of the ids and four 16-byte stores of the offsets.
    _mm_storeu_si128(reinterpret_cast<__m128i*>(cj + n),
                     _mm_loadu_si128(reinterpret_cast<const __m128i*>(&s_.grid.slots[c * 4])));
    const __m128d vx2 = _mm_set1_pd(xo), vy2 = _mm_set1_pd(yo);
    _mm_storeu_pd(cxo + n, vx2);
    _mm_storeu_pd(cxo + n + 2, vx2);
    _mm_storeu_pd(cyo + n, vy2);
    _mm_storeu_pd(cyo + n + 2, vy2);
    return n + s_.grid.occ[c];
  }
  for (int m = 0; m < s_.grid.occ[c]; ++m, ++n) {
    cj[n] = s_.grid.slots[c * static_cast<std::size_t>(s_.grid.K) + m];
    cxo[n] = xo;
    cyo[n] = yo;
  }
  return n;
}

// Interior cells (no image shift): only the ids are gathered; earliest<false> then takes
// i's own position for every candidate.
template <int D>
inline int EventLoopT<D>::gather_ids(int n, std::size_t c) requires(D == 2) {
  _mm_storeu_si128(reinterpret_cast<__m128i*>(cand_.data() + n),
                   _mm_loadu_si128(reinterpret_cast<const __m128i*>(&s_.grid.slots[c * 4])));
  return n + s_.grid.occ[c];
}

// Earliest collision time from `now` of particle i (at `now`) with candidates [0, n),
// evaluated two at a time branch-free; who = -1 and best = inf when there is none.
// Shifted = false: no candidate is a periodic image (cand_x_/cand_y_ are not read).
template <int D>
template <bool Shifted>
inline void EventLoopT<D>::earliest(int i, int n, double& best_out,
                                    std::int32_t& who) requires(D == 2) {
  const P& q = s_.p[static_cast<std::size_t>(i)];
  std::int32_t* __restrict cj = cand_.data();
  double* __restrict cxo = cand_x_.data();
  double* __restrict cyo = cand_y_.data();
  // Pad to an even count with i itself (b = 0: never a collision).
  cj[n] = i;
  if constexpr (Shifted) {
    cxo[n] = q.x;
    cyo[n] = q.y;
  }
  const __m128d vxi = _mm_set1_pd(q.x), vyi = _mm_set1_pd(q.y);
  const P* __restrict pp = s_.p.data();
  const __m128d vnow = _mm_set1_pd(s_.now), vxi2 = _mm_set1_pd(q.vx), vyi2 = _mm_set1_pd(q.vy);
  const __m128d four = _mm_set1_pd(4.0), zero = _mm_setzero_pd(), inf = _mm_set1_pd(kInf);
  __m128d vbest = _mm_set_sd(kInf);
  std::int32_t what = -1;
  for (int m = 0; m < n; m += 2) {
    const std::int32_t j0 = cj[m], j1 = cj[m + 1];
    const P& a = pp[j0];
    const P& b1 = pp[j1];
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
template <int D>
inline void EventLoopT<D>::schedule(int i, double dt_cross, std::int32_t code) {
  const P& q = s_.p[static_cast<std::size_t>(i)];
  const double tc = s_.now + dt_cross;
  if (q.col_t < tc) {
    s_.cal.push(Event{q.col_t, i, tag_of(q.count, 0)});
  } else if (tc < kInf) {
    s_.cal.push(Event{tc, i, tag_of(q.count, code)});
  }
}

template <int D>
inline void EventLoopT<D>::set_candidate(P& q, double dt, std::int32_t who) {
  q.col_t = s_.now + dt;
  q.col_partner = who;
  q.col_stamp = who >= 0 ? s_.p[static_cast<std::size_t>(who)].count : 0u;
}

// Earliest of i's cell crossing and its collisions with the particles of the 3x3 cells
// around it; i must be at `now`.
template <int D>
inline void EventLoopT<D>::predict(int i) requires(D == 2) {
  P& q = s_.p[static_cast<std::size_t>(i)];
  double dt_cross;
  std::int32_t code;
  crossing(q, dt_cross, code);
  const int cx = static_cast<int>(q.cell & 0xffffu), cy = static_cast<int>(q.cell >> 16);
  double dt;
  std::int32_t who;
  int n = 0;
  if (s_.grid.interior(cx, cy)) {
    const std::size_t c0 =
        static_cast<std::size_t>(cy - 1) * s_.grid.nc + static_cast<std::size_t>(cx);
    for (int d = 0; d < 3; ++d) {
      const std::size_t c = c0 + static_cast<std::size_t>(d) * s_.grid.nc;
      n = gather_ids(gather_ids(gather_ids(n, c - 1), c), c + 1);
    }
    earliest<false>(i, n, dt, who);
  } else {
    int cols[3];
    double sx[3];
    for (int d = 0; d < 3; ++d) {
      cols[d] = cx + d - 1;
      sx[d] = s_.grid.wrap(cols[d]);
    }
    for (int d = 0; d < 3; ++d) {
      int b = cy + d - 1;
      const double yo = q.y - s_.grid.wrap(b);
      const std::size_t rowbase = static_cast<std::size_t>(b) * s_.grid.nc;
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
template <int D>
inline void EventLoopT<D>::cross(int i, std::int32_t what) requires(D == 2) {
  const auto k = static_cast<std::size_t>(i);
  advance_particle(i);
  P& q = s_.p[k];
  const std::uint32_t c = q.cell;
  int cx = static_cast<int>(c & 0xffffu), cy = static_cast<int>(c >> 16);
  // The periodic wrap of a particle: at the box edges only (the image count, when tracked).
  switch (what) {
    case kCrossXp:
      if (++cx == s_.grid.nc) {
        cx = 0, q.x -= s_.grid.L;
        if (!s_.image.empty()) ++s_.image[k].x;
      }
      break;
    case kCrossXm:
      if (--cx < 0) {
        cx = s_.grid.nc - 1, q.x += s_.grid.L;
        if (!s_.image.empty()) --s_.image[k].x;
      }
      break;
    case kCrossYp:
      if (++cy == s_.grid.nc) {
        cy = 0, q.y -= s_.grid.L;
        if (!s_.image.empty()) ++s_.image[k].y;
      }
      break;
    default:
      if (--cy < 0) {
        cy = s_.grid.nc - 1, q.y += s_.grid.L;
        if (!s_.image.empty()) --s_.image[k].y;
      }
      break;
  }
  s_.grid.remove(s_.grid.lin(c), i);
  const std::uint32_t nc_ = static_cast<std::uint32_t>(cx) | (static_cast<std::uint32_t>(cy) << 16);
  q.cell = nc_;
  s_.grid.insert(s_.grid.lin(nc_), i);
  ++s_.counters.cell_crossings;
  const bool keep =
      s_.grid.nc >= 4 &&
      (q.col_partner < 0 || s_.p[static_cast<std::size_t>(q.col_partner)].count == q.col_stamp);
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
  if (s_.grid.interior(cx, cy)) {  // no image shift
    const int a = along_x ? cx + step : cx, b = along_x ? cy : cy + step;
    const std::size_t mid = static_cast<std::size_t>(b) * s_.grid.nc + static_cast<std::size_t>(a);
    const std::size_t side = along_x ? static_cast<std::size_t>(s_.grid.nc) : 1;
    n = gather_ids(gather_ids(gather_ids(n, mid - side), mid), mid + side);
    earliest<false>(i, n, dt, who);
  } else {
    for (int d = -1; d <= 1; ++d) {
      int a = along_x ? cx + step : cx + d, b = along_x ? cy + d : cy + step;
      const double xo = q.x - s_.grid.wrap(a), yo = q.y - s_.grid.wrap(b);
      n = gather(n, static_cast<std::size_t>(b) * s_.grid.nc + static_cast<std::size_t>(a), xo, yo);
    }
    earliest(i, n, dt, who);
  }
  if (s_.now + dt < q.col_t) set_candidate(q, dt, who);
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
template <int D>
inline void EventLoopT<D>::prefetch_pipeline() const requires(D == 2) {
  if (!pipelined_) return;
  const std::span<const Event> ahead = s_.cal.ahead(kAheadRecord + 1);
  const std::size_t n = ahead.size();
  if (n > kAheadRecord) prefetch(&s_.p[static_cast<std::size_t>(ahead[kAheadRecord].id)]);
  if (n > kAheadCells && s_.is_current(ahead[kAheadCells])) fetch_cells(ahead[kAheadCells]);
  if (n > kAheadNeighbours && s_.is_current(ahead[kAheadNeighbours]))
    fetch_neighbours(ahead[kAheadNeighbours]);
}

// The cell lists an event scans, and its partner's record.
template <int D>
inline void EventLoopT<D>::fetch_cells(const Event& e) const requires(D == 2) {
  const std::int32_t what = s_.what_of(e);
  fetch_lists(e.id, what);
  if (what >= 0) {
    prefetch(&s_.p[static_cast<std::size_t>(what)]);
    if (s_.rot) {
      prefetch(&s_.omega[static_cast<std::size_t>(e.id)]);
      prefetch(&s_.omega[static_cast<std::size_t>(what)]);
    }
  }
}

// The records of the particles in those cells, and the partner's cell lists.
template <int D>
inline void EventLoopT<D>::fetch_neighbours(const Event& e) const requires(D == 2) {
  const std::int32_t what = s_.what_of(e);
  for_scan_cells(e.id, what, [&](std::size_t cc) {
    for (int m = 0; m < s_.grid.occ[cc]; ++m)
      prefetch(&s_.p[static_cast<std::size_t>(s_.grid.slots[cc * 4 + m])]);
  });
  if (what >= 0) fetch_lists(what, 0);  // the partner's 3x3 cells
}

// The cell lists of the cells an event of particle i with this code scans.
template <int D>
inline void EventLoopT<D>::fetch_lists(std::int32_t i, std::int32_t code) const requires(D == 2) {
  for_scan_cells(i, code, [&](std::size_t cc) {
    prefetch(&s_.grid.slots[cc * 4]);
    prefetch(&s_.grid.occ[cc]);
  });
}

// The cells an event of particle i scans, as f(cell): a collision (code >= 0) the 3x3
// cells around i; a crossing the three cells beyond the one i enters.
template <int D>
template <class F>
inline void EventLoopT<D>::for_scan_cells(std::int32_t i, std::int32_t code, F&& f) const
    requires(D == 2) {
  const std::uint32_t c = s_.p[static_cast<std::size_t>(i)].cell;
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
    s_.grid.wrap(b);
    for (int e = 0; e < nx; ++e) {
      int a = cx + ex + e;
      s_.grid.wrap(a);
      f(static_cast<std::size_t>(b) * s_.grid.nc + static_cast<std::size_t>(a));
    }
  }
}

template <int D>
template <bool Rough, bool TC>
inline void EventLoopT<D>::collide_pair(int i, int j) requires(D == 2) {
  const auto ki = static_cast<std::size_t>(i), kj = static_cast<std::size_t>(j);
  advance_particle(i);
  advance_particle(j);
  P& a = s_.p[ki];
  P& b = s_.p[kj];
  const double dx = min_image(a.x - b.x, s_.grid.L), dy = min_image(a.y - b.y, s_.grid.L);
  const double inv = 1.0 / std::sqrt(dx * dx + dy * dy);
  const double nx = dx * inv, ny = dy * inv;
  const CollisionCoeffs* cf = &coeff_;
  if constexpr (TC) {
    if (s_.now - s_.tlast[ki] < s_.model.tc || s_.now - s_.tlast[kj] < s_.model.tc) {
      cf = &coeff_tc_;
      ++s_.counters.tc_collisions;
    }
    s_.tlast[ki] = s_.now;
    s_.tlast[kj] = s_.now;
  }
  if (log_) [[unlikely]]
    log_collision(-((a.vx - b.vx) * nx + (a.vy - b.vy) * ny));
  integrate_energy();
  double lost;
  if constexpr (Rough) {
    double& w1 = s_.omega[ki];
    double& w2 = s_.omega[kj];
    const double rot0 = w1 * w1 + w2 * w2;
    lost = collide<true>(*cf, nx, ny, a.vx, a.vy, w1, b.vx, b.vy, w2);
    const double d_rot = 0.5 * s_.model.q * ((w1 * w1 + w2 * w2) - rot0);
    s_.E_rot += d_rot;
    s_.E_tr -= lost + d_rot;
  } else {
    double w1 = 0, w2 = 0;
    lost = collide<false>(*cf, nx, ny, a.vx, a.vy, w1, b.vx, b.vy, w2);
    s_.E_tr -= lost;
  }
  kahan_add(s_.counters.dissipated, s_.diss_comp, lost);
  ++a.count;
  ++b.count;
  ++s_.counters.collisions;
#if defined(ROUGHGAS_CHECK_OVERLAPS) && ROUGHGAS_CHECK_OVERLAPS
  check_overlap(i);
  check_overlap(j);
#endif
  predict(i);
  predict(j);
}

template <int D>
void EventLoopT<D>::log_collision(double un) {
  CollisionLog& g = *log_;
  ++g.n;
  g.sum += un;
  g.sum2 += un * un;
  const double k = g.bin_width > 0 ? un / g.bin_width : -1.0;
  if (k >= 0 && k < static_cast<double>(g.counts.size())) {
    ++g.counts[static_cast<std::size_t>(k)];
  } else {
    ++g.overflow;
  }
}

// Adds E dt since the last mark to the energies' time integrals and moves the mark to now: call
// before every change of E_tr or E_rot (and at a re-basing, which moves the time origin).
template <int D>
inline void EventLoopT<D>::integrate_energy() {
  const double dt = s_.now - s_.e_mark;
  kahan_add(s_.itr, s_.itr_comp, s_.E_tr * dt);
  kahan_add(s_.irot, s_.irot_comp, s_.E_rot * dt);
  s_.e_mark = s_.now;
}

// The integrals up to now into the counters; changes nothing that is accumulated.
template <int D>
inline void EventLoopT<D>::publish_energy() {
  const double dt = s_.now - s_.e_mark;
  s_.counters.E_tr_dt = s_.itr + s_.E_tr * dt;
  s_.counters.E_rot_dt = s_.irot + s_.E_rot * dt;
}

template <int D>
inline void EventLoopT<D>::check_overlap(int i) const {
  const double g = s_.gap_of(i);
  if (g < -1e-9) {
    throw std::logic_error("engine: overlap " + std::to_string(g) + " after collision of " +
                           std::to_string(i));
  }
}

template <int D>
inline double EventLoopT<D>::kick_time(std::uint64_t k, double f) const {
  return s_.rel(static_cast<double>(k) / f);
}

template <int D>
inline void EventLoopT<D>::schedule_kicks() {
  s_.next_rot =
      fx_.has(Effect::rot_drive) ? kick_time(s_.rot_kicks + 1, s_.model.rotational->f_dr) : kInf;
  s_.next_tr =
      fx_.has(Effect::tr_drive) ? kick_time(s_.tr_kicks + 1, s_.model.translational->f_dr) : kInf;
}

template <int D>
inline void EventLoopT<D>::rot_kick() {
  integrate_energy();
  Normals g{stream_key(s_.seed, s_.stream), kRotKick, s_.rot_kicks};
  const double s = std::sqrt(s_.model.rotational->T_dr / s_.model.q);
  double sum = 0;
  for (std::size_t k = 0; k < s_.omega.size(); ++k) {
    const double o = s_.omega[k];
    const double n = o + s * g.next();
    s_.omega[k] = n;
    sum += n * n - o * o;
  }
  kahan_add(s_.counters.injected, s_.inj_comp, 0.5 * s_.model.q * sum);
  s_.E_rot += 0.5 * s_.model.q * sum;
  ++s_.rot_kicks;
  ++s_.counters.kicks;
  s_.next_rot = kick_time(s_.rot_kicks + 1, s_.model.rotational->f_dr);
}

template <int D>
inline void EventLoopT<D>::sync_all() {
  for (int i = 0; i < s_.N; ++i) advance_particle(i);
}

template <int D>
inline void EventLoopT<D>::tr_kick() requires(D == 2) {
  integrate_energy();
  sync_all();
  Normals g{stream_key(s_.seed, s_.stream), kTrKick, s_.tr_kicks};
  const double s = std::sqrt(s_.model.translational->T_dr);
  auto& kx = kick_x_;
  auto& ky = kick_y_;
  kx.resize(static_cast<std::size_t>(s_.N));
  ky.resize(static_cast<std::size_t>(s_.N));
  double mx = 0, my = 0;
  for (std::size_t k = 0; k < kx.size(); ++k) {
    kx[k] = s * g.next();
    ky[k] = s * g.next();
    mx += kx[k];
    my += ky[k];
  }
  mx /= s_.N;
  my /= s_.N;
  double sum = 0;
  for (std::size_t k = 0; k < kx.size(); ++k) {
    P& q = s_.p[k];
    const double ox = q.vx, oy = q.vy;
    q.vx += kx[k] - mx;
    q.vy += ky[k] - my;
    sum += (q.vx * q.vx - ox * ox) + (q.vy * q.vy - oy * oy);
  }
  kahan_add(s_.counters.injected, s_.inj_comp, 0.5 * sum);
  s_.E_tr += 0.5 * sum;
  ++s_.tr_kicks;
  ++s_.counters.kicks;
  s_.next_tr = kick_time(s_.tr_kicks + 1, s_.model.translational->f_dr);
  predict_all();
  refresh_guard();
}

// Collapse threshold: a fraction of the current Enskog mean free time.
template <int D>
inline void EventLoopT<D>::refresh_guard() requires(D == 2) {
  const double nu = s_.model.area_fraction;
  const double T = s_.T_tr();
  s_.guard_eps = T > 0 ? kGuardFraction / enskog_rate(nu, henderson_g(nu), T) : 0.0;
}

// Moves the time origin to `now` so stored times stay small; optionally renumbers.
template <int D>
inline void EventLoopT<D>::rebase() {
  integrate_energy();
  sync_all();
  const double d = s_.now;
  for (P& q : s_.p) {
    q.t = 0.0;
    q.col_t -= d;  // same rounding as the event times below
  }
  for (auto& v : s_.tlast) v -= d;
  std::vector<Event> ev = s_.current_events();
  for (Event& e : ev) e.t -= d;
  // off += d exactly, as a double-double (two-sum).
  const double s = s_.off_hi + d;
  const double bp = s - s_.off_hi;
  const double err = (s_.off_hi - (s - bp)) + (d - bp);
  s_.off_hi = s;
  s_.off_lo += err;
  const double s2 = s_.off_hi + s_.off_lo;
  s_.off_lo -= s2 - s_.off_hi;
  s_.off_hi = s2;
  s_.guard_t0 -= d;
  s_.now = 0.0;
  s_.e_mark = 0.0;
  // The running energies from the particles, so their rounding never accumulates.
  s_.E_tr = s_.E_tr_sum();
  s_.E_rot = s_.E_rot_sum();
  schedule_kicks();
  refresh_guard();
  s_.events_since_rebase = 0;
  ++s_.rebases;
  if (renumber_) renumber_by_cell(ev);
  s_.cal.rebuild(ev);
}

// Fresh events for everyone (start, translational kicks); the calendar tunes itself to
// them at the next top().
template <int D>
inline void EventLoopT<D>::predict_all() {
  s_.cal.clear();
  for (int i = 0; i < s_.N; ++i) predict(i);
}

// Sorts particles by cell (row-major) so neighbours are close in memory. Call with all
// particles synchronised; `ev` (the current events) and counters follow their particles.
template <int D>
void EventLoopT<D>::renumber_by_cell(std::vector<Event>& ev) {
  const std::size_t nn = static_cast<std::size_t>(s_.N);
  const std::size_t ncell = s_.grid.ncells();
  std::vector<std::int32_t> start(ncell + 1, 0);
  for (std::size_t k = 0; k < nn; ++k) ++start[s_.grid.lin(s_.p[k].cell) + 1];
  for (std::size_t c = 0; c < ncell; ++c) start[c + 1] += start[c];
  std::vector<std::int32_t> new_of(nn);
  for (std::size_t k = 0; k < nn; ++k) new_of[k] = start[s_.grid.lin(s_.p[k].cell)]++;
  for (P& q : s_.p)
    if (q.col_partner >= 0) q.col_partner = new_of[static_cast<std::size_t>(q.col_partner)];
  for (Event& e : ev) e.id = new_of[static_cast<std::size_t>(e.id)];
  if (s_.id.empty()) {
    s_.id.resize(nn);
    for (std::size_t k = 0; k < nn; ++k) s_.id[k] = static_cast<std::int32_t>(k);
  }
  // In place, one cycle of new_of at a time, all arrays together: a copy of the records
  // alone would be 64 bytes per particle at the peak (start and re-basings). A done entry
  // is marked by the sign bit of new_of (ids are below 2^31).
  constexpr std::int32_t kDone = std::numeric_limits<std::int32_t>::min();
  const bool has_omega = !s_.omega.empty(), has_tlast = !s_.tlast.empty(),
             has_image = !s_.image.empty();
  for (std::size_t k = 0; k < nn; ++k) {
    if (new_of[k] < 0 || static_cast<std::size_t>(new_of[k]) == k) {
      new_of[k] |= kDone;
      continue;
    }
    // Carry entry k along its cycle: put it at new_of[k], pick up what was there, and so on
    // until the cycle comes back to k.
    P p = s_.p[k];
    std::int32_t id = s_.id[k];
    std::array<double, S::kSpin> w{};
    if (has_omega)
      for (std::size_t c = 0; c < S::kSpin; ++c) w[c] = s_.omega[k * S::kSpin + c];
    double tl = has_tlast ? s_.tlast[k] : 0.0;
    typename S::Img im{};
    if (has_image) im = s_.image[k];
    std::size_t j = static_cast<std::size_t>(new_of[k]);
    new_of[k] |= kDone;
    for (;;) {
      std::swap(p, s_.p[j]);
      std::swap(id, s_.id[j]);
      if (has_omega)
        for (std::size_t c = 0; c < S::kSpin; ++c) std::swap(w[c], s_.omega[j * S::kSpin + c]);
      if (has_tlast) std::swap(tl, s_.tlast[j]);
      if (has_image) std::swap(im, s_.image[j]);
      const std::int32_t nxt = new_of[j];
      new_of[j] |= kDone;
      if (j == k) break;
      j = static_cast<std::size_t>(nxt);
    }
  }
  s_.grid.rebuild(s_.p);
  ++s_.renumbers;
}

// ------------------------------------------------------------------ dimension 3
// Spheres: the same events with a z axis, 27 neighbour cells and scalar prediction (no
// prefetch pipeline, no partial re-prediction at a crossing: both are 2D measurements).
template <int D>
inline void EventLoopT<D>::advance_particle(int i) requires(D == 3) {
  P& q = s_.p[static_cast<std::size_t>(i)];
  const double dt = s_.now - q.t;
  q.x += q.vx * dt;
  q.y += q.vy * dt;
  q.z += q.vz * dt;
  q.t = s_.now;
}

template <int D>
inline void EventLoopT<D>::crossing(const P& q, double& dt, std::int32_t& code) const
    requires(D == 3) {
  const int c[3] = {CellGrid3::cx_of(q.cell), CellGrid3::cy_of(q.cell), CellGrid3::cz_of(q.cell)};
  const double pos[3] = {q.x, q.y, q.z}, vel[3] = {q.vx, q.vy, q.vz};
  dt = kInf;
  code = kNone;
  for (int k = 0; k < 3; ++k) {
    double tk = kInf;
    std::int32_t ek = kNone;
    if (vel[k] > 0) {
      tk = ((c[k] + 1) * s_.grid.w - pos[k]) / vel[k];
      ek = -(2 * k + 1);
    } else if (vel[k] < 0) {
      tk = (c[k] * s_.grid.w - pos[k]) / vel[k];
      ek = -(2 * k + 2);
    }
    if (tk < dt) dt = tk, code = ek;
  }
  dt = std::max(dt, 0.0);
}

// Earliest of i's cell crossing and its collisions with the spheres of the 27 cells around
// it (each with its cell's image shift); i must be at `now`.
template <int D>
inline void EventLoopT<D>::predict(int i) requires(D == 3) {
  P& q = s_.p[static_cast<std::size_t>(i)];
  double dt_cross;
  std::int32_t code;
  crossing(q, dt_cross, code);
  const CellGrid3& g = s_.grid;
  std::int32_t* __restrict cj = cand_.data();
  double* __restrict sh = cand_x_.data();
  int n = 0;
  const int cx = CellGrid3::cx_of(q.cell), cy = CellGrid3::cy_of(q.cell),
            cz = CellGrid3::cz_of(q.cell);
  for (int ez = -1; ez <= 1; ++ez) {
    int zc = cz + ez;
    const double sz = g.wrap(zc);
    for (int ey = -1; ey <= 1; ++ey) {
      int yc = cy + ey;
      const double sy = g.wrap(yc);
      for (int ex = -1; ex <= 1; ++ex) {
        int xc = cx + ex;
        const double sx = g.wrap(xc);
        const std::size_t cc = g.lin(CellGrid3::pack(xc, yc, zc));
        const std::int32_t* sl = &g.slots[cc * static_cast<std::size_t>(g.K)];
        for (std::uint32_t m = 0; m < g.occ[cc]; ++m, ++n) {
          cj[n] = sl[m];
          sh[3 * n] = sx;
          sh[3 * n + 1] = sy;
          sh[3 * n + 2] = sz;
        }
      }
    }
  }
  double best = kInf;
  std::int32_t who = -1;
  const P* __restrict pp = s_.p.data();
  for (int m = 0; m < n; ++m) {
    const std::int32_t j = cj[m];
    if (j == i) continue;  // itself, or its own image in a tiny box (never approaching)
    const P& o = pp[j];
    const double dtj = s_.now - o.t;
    const double rx = q.x - (o.x + o.vx * dtj + sh[3 * m]);
    const double ry = q.y - (o.y + o.vy * dtj + sh[3 * m + 1]);
    const double rz = q.z - (o.z + o.vz * dtj + sh[3 * m + 2]);
    const double gx = q.vx - o.vx, gy = q.vy - o.vy, gz = q.vz - o.vz;
    const double b = rx * gx + ry * gy + rz * gz;
    if (!(b < 0)) continue;
    const double cc = rx * rx + ry * ry + rz * rz - 4.0;
    double dt;
    if (cc <= 0) {
      dt = 0.0;  // touching (rounding) and approaching: collides now
    } else {
      const double disc = b * b - (gx * gx + gy * gy + gz * gz) * cc;
      if (!(disc > 0)) continue;
      dt = cc / (std::sqrt(disc) - b);  // the stable root
    }
    if (dt < best) best = dt, who = j;
  }
  set_candidate(q, best, who);
  schedule(i, dt_cross, code);
}

template <int D>
inline void EventLoopT<D>::cross(int i, std::int32_t what) requires(D == 3) {
  const auto k = static_cast<std::size_t>(i);
  advance_particle(i);
  P& q = s_.p[k];
  const std::uint32_t c = q.cell;
  int cc[3] = {CellGrid3::cx_of(c), CellGrid3::cy_of(c), CellGrid3::cz_of(c)};
  const int axis = (-what - 1) / 2;
  const bool up = (-what - 1) % 2 == 0;
  double* pos[3] = {&q.x, &q.y, &q.z};
  std::int32_t delta = 0;
  if (up && ++cc[axis] == s_.grid.nc) {
    cc[axis] = 0, *pos[axis] -= s_.grid.L, delta = 1;
  } else if (!up && --cc[axis] < 0) {
    cc[axis] = s_.grid.nc - 1, *pos[axis] += s_.grid.L, delta = -1;
  }
  if (delta != 0 && !s_.image.empty()) {
    Image3& im = s_.image[k];
    (axis == 0 ? im.x : axis == 1 ? im.y : im.z) += delta;
  }
  s_.grid.remove(s_.grid.lin(c), i);
  q.cell = CellGrid3::pack(cc[0], cc[1], cc[2]);
  s_.grid.insert(s_.grid.lin(q.cell), i);
  ++s_.counters.cell_crossings;
  predict(i);
}

template <int D>
template <bool Rough, bool TC>
inline void EventLoopT<D>::collide_pair(int i, int j) requires(D == 3) {
  const auto ki = static_cast<std::size_t>(i), kj = static_cast<std::size_t>(j);
  advance_particle(i);
  advance_particle(j);
  P& a = s_.p[ki];
  P& b = s_.p[kj];
  const double L = s_.grid.L;
  const double dx = min_image(a.x - b.x, L), dy = min_image(a.y - b.y, L),
               dz = min_image(a.z - b.z, L);
  const double inv = 1.0 / std::sqrt(dx * dx + dy * dy + dz * dz);
  const double n[3] = {dx * inv, dy * inv, dz * inv};
  const CollisionCoeffs* cf = &coeff_;
  if constexpr (TC) {
    if (s_.now - s_.tlast[ki] < s_.model.tc || s_.now - s_.tlast[kj] < s_.model.tc) {
      cf = &coeff_tc_;
      ++s_.counters.tc_collisions;
    }
    s_.tlast[ki] = s_.now;
    s_.tlast[kj] = s_.now;
  }
  double v1[3] = {a.vx, a.vy, a.vz}, v2[3] = {b.vx, b.vy, b.vz};
  if (log_) [[unlikely]]
    log_collision(-((v1[0] - v2[0]) * n[0] + (v1[1] - v2[1]) * n[1] + (v1[2] - v2[2]) * n[2]));
  integrate_energy();
  double lost;
  if constexpr (Rough) {
    double* w1 = &s_.omega[3 * ki];
    double* w2 = &s_.omega[3 * kj];
    auto sq = [](const double* w) { return w[0] * w[0] + w[1] * w[1] + w[2] * w[2]; };
    const double rot0 = sq(w1) + sq(w2);
    lost = collide3<true>(*cf, n, v1, w1, v2, w2);
    const double d_rot = 0.5 * s_.model.q * ((sq(w1) + sq(w2)) - rot0);
    s_.E_rot += d_rot;
    s_.E_tr -= lost + d_rot;
  } else {
    double w1[3] = {0, 0, 0}, w2[3] = {0, 0, 0};
    lost = collide3<false>(*cf, n, v1, w1, v2, w2);
    s_.E_tr -= lost;
  }
  a.vx = v1[0], a.vy = v1[1], a.vz = v1[2];
  b.vx = v2[0], b.vy = v2[1], b.vz = v2[2];
  kahan_add(s_.counters.dissipated, s_.diss_comp, lost);
  ++a.count;
  ++b.count;
  ++s_.counters.collisions;
#if defined(ROUGHGAS_CHECK_OVERLAPS) && ROUGHGAS_CHECK_OVERLAPS
  check_overlap(i);
  check_overlap(j);
#endif
  predict(i);
  predict(j);
}

// Every velocity component kicked (zero net momentum): T_tr = M<v^2>/3 rises by T_dr (1 - 1/N).
template <int D>
inline void EventLoopT<D>::tr_kick() requires(D == 3) {
  integrate_energy();
  sync_all();
  Normals g{stream_key(s_.seed, s_.stream), kTrKick, s_.tr_kicks};
  const double s = std::sqrt(s_.model.translational->T_dr);
  auto& kx = kick_x_;
  const auto n = static_cast<std::size_t>(s_.N);
  kx.resize(3 * n);
  double m[3] = {0, 0, 0};
  for (std::size_t k = 0; k < 3 * n; ++k) {
    kx[k] = s * g.next();
    m[k % 3] += kx[k];
  }
  for (double& c : m) c /= s_.N;
  double sum = 0;
  for (std::size_t k = 0; k < n; ++k) {
    P& q = s_.p[k];
    const double ox = q.vx, oy = q.vy, oz = q.vz;
    q.vx += kx[3 * k] - m[0];
    q.vy += kx[3 * k + 1] - m[1];
    q.vz += kx[3 * k + 2] - m[2];
    sum += (q.vx * q.vx - ox * ox) + (q.vy * q.vy - oy * oy) + (q.vz * q.vz - oz * oz);
  }
  kahan_add(s_.counters.injected, s_.inj_comp, 0.5 * sum);
  s_.E_tr += 0.5 * sum;
  ++s_.tr_kicks;
  ++s_.counters.kicks;
  s_.next_tr = kick_time(s_.tr_kicks + 1, s_.model.translational->f_dr);
  predict_all();
  refresh_guard();
}

template <int D>
inline void EventLoopT<D>::refresh_guard() requires(D == 3) {
  const double phi = s_.model.volume_fraction;
  const double T = s_.T_tr();
  s_.guard_eps = T > 0 ? kGuardFraction / enskog_rate_3d(phi, carnahan_starling_g(phi), T) : 0.0;
}

// ------------------------------------------------------------------ the loop
// The work limit is checked at the top of each pass, where no event is half done: stopping
// there and calling again continues exactly where this call left off (one increment and one
// compare per pass; a kick adds the N particles it touches).
template <int D>
template <Effects E>
AdvanceStatus EventLoopT<D>::run(EventLoopT& l, double t_end_abs, std::uint64_t limit,
                                 std::uint64_t work_limit) {
  constexpr bool kRotDrive = E.has(Effect::rot_drive), kTrDrive = E.has(Effect::tr_drive);
  S& s = l.s_;
  double t_end = s.rel(t_end_abs);
  std::uint64_t work = 0;
  for (;;) {
    if (++work > work_limit) return AdvanceStatus::work_limit;
    const Event* next = s.cal.top();
    const double t_next = next ? next->t : kInf;
    if constexpr (kRotDrive || kTrDrive) {
      const double tk = std::min(s.next_rot, s.next_tr);
      if (tk <= t_next) {
        if (!(tk < t_end)) break;
        work += static_cast<std::uint64_t>(s.N);
        s.now = tk;
        if (kRotDrive && s.next_rot == tk) l.rot_kick();
        if (kTrDrive && s.next_tr == tk) l.tr_kick();
        continue;
      }
    }
    if (!(t_next < t_end)) break;
    const Event top = *next;
    s.cal.pop();
    l.prefetch_pipeline();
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
        l.advance_particle(i);
        l.predict(i);
      } else {
        l.collide_pair<E.has(Effect::rough), E.has(Effect::tc)>(i, what);
        if (++s.guard_n == kGuardWindow) {
          const bool stuck = s.now - s.guard_t0 <= s.guard_eps;
          s.guard_n = 0;
          s.guard_t0 = s.now;
          if (stuck) return AdvanceStatus::collapse;
        }
        if (++s.events_since_rebase >= l.rebase_every_) {
          l.rebase();
          t_end = s.rel(t_end_abs);
        }
        if (s.counters.collisions >= limit) return AdvanceStatus::collision_limit;
        continue;
      }
    } else {
      l.cross(i, what);
    }
    if (++s.events_since_rebase >= l.rebase_every_) {
      l.rebase();
      t_end = s.rel(t_end_abs);
    }
  }
  return AdvanceStatus::reached_time;
}

// One instantiation of the loop per combination of effects, indexed by Effects::bits.
template <int D>
template <std::size_t... I>
constexpr std::array<typename EventLoopT<D>::Run, sizeof...(I)> EventLoopT<D>::runs(
    std::index_sequence<I...>) {
  return {&EventLoopT::template run<Effects{static_cast<unsigned>(I)}>...};
}

// ------------------------------------------------------------------ set-up
template <int D>
EventLoopT<D>::EventLoopT(S s) : s_(std::move(s)), fx_(Effects::of(s_.model)) {
  static constexpr auto kRuns = runs(std::make_index_sequence<Effects::kCombinations>{});
  run_ = kRuns[fx_.bits];
  const Model& m = s_.model;
  coeff_ = CollisionCoeffs::make(m.r, m.r_t, m.q);
  coeff_tc_ = coeff_.elastic_normal();
  const auto n = static_cast<std::uint64_t>(s_.N);
  rebase_every_ = std::min<std::uint64_t>(32ull * n + 4096, 1ull << 28);
  renumber_ = renumbers_by_cell(s_.N);
  pipelined_ = s_.N >= ROUGHGAS_PREFETCH_MIN_N && s_.grid.nc >= 4 && s_.grid.K == 4;
  constexpr int kNeighbourCells = D == 2 ? 9 : 27;
  cand_.assign(static_cast<std::size_t>(kNeighbourCells * s_.grid.K + 6), 0);
  cand_x_.assign((D == 2 ? 1 : 3) * cand_.size(), 0.0);
  if constexpr (D == 2) cand_y_.assign(cand_.size(), 0.0);
}

template <int D>
EventLoopT<D> EventLoopT<D>::start(S s) {
  EventLoopT l(std::move(s));
  std::vector<Event> none;
  l.renumber_by_cell(none);
  l.s_.renumbers = 0;
  l.s_.id.clear();  // ids are the order after this first renumbering
  l.s_.id.shrink_to_fit();
  l.predict_all();
  l.schedule_kicks();
  l.refresh_guard();
  l.s_.E_tr = l.s_.E_tr_sum();
  l.s_.E_rot = l.s_.E_rot_sum();
  l.s_.e_mark = l.s_.now;
  l.publish_energy();
  return l;
}

template <int D>
EventLoopT<D> EventLoopT<D>::resume(S s) {
  return EventLoopT(std::move(s));
}

template <int D>
AdvanceStatus EventLoopT<D>::advance(double t_end, std::uint64_t collision_limit,
                                     std::uint64_t work_limit) {
  if (s_.counters.collisions >= collision_limit) return AdvanceStatus::collision_limit;
  if (!(t_end > s_.time_abs)) return AdvanceStatus::reached_time;
  const AdvanceStatus st =
      run_(*this, t_end, collision_limit, std::max<std::uint64_t>(work_limit, 1));
  if (st == AdvanceStatus::reached_time) {
    s_.now = std::max(s_.now, s_.rel(t_end));
    s_.time_abs = t_end;
  } else {
    s_.time_abs = s_.off_hi + (s_.off_lo + s_.now);
    // Events before t_end may remain after a work-limit stop: time() must stay below t_end,
    // or the next call would return at once instead of processing them.
    if (st == AdvanceStatus::work_limit)
      s_.time_abs = std::min(s_.time_abs, std::nextafter(t_end, -kInf));
  }
  publish_energy();
  return st;
}

template <int D>
typename EventLoopT<D>::S& EventLoopT<D>::retire() {
  s_.cal.clear();
  s_.grid.slots = decltype(s_.grid.slots)();  // (`= {}` would keep the capacity)
  s_.grid.occ = decltype(s_.grid.occ)();
  cand_ = decltype(cand_)();
  cand_x_ = decltype(cand_x_)();
  cand_y_ = decltype(cand_y_)();
  kick_x_ = decltype(kick_x_)();
  kick_y_ = decltype(kick_y_)();
  return s_;
}

template <int D>
std::size_t EventLoopT<D>::bytes() const {
  auto b = [](const auto& v) { return v.capacity() * sizeof(v[0]); };
  return s_.bytes() + b(cand_) + b(cand_x_) + b(cand_y_) + b(kick_x_) + b(kick_y_) + sizeof(*this);
}

// The members used outside this file, per dimension; the rest follow from them. Not `template
// class EventLoopT<D>`: clang 14 (the fuzz build) instantiates every member then, even those
// whose requires(D == n) is not satisfied.
#define ROUGHGAS_EVENT_LOOP(D)                                                         \
  template EventLoopT<D> EventLoopT<D>::start(StateT<D>);                              \
  template EventLoopT<D> EventLoopT<D>::resume(StateT<D>);                             \
  template AdvanceStatus EventLoopT<D>::advance(double, std::uint64_t, std::uint64_t); \
  template StateT<D>& EventLoopT<D>::retire();                                         \
  template std::size_t EventLoopT<D>::bytes() const;
ROUGHGAS_EVENT_LOOP(2)
ROUGHGAS_EVENT_LOOP(3)
#undef ROUGHGAS_EVENT_LOOP

}  // namespace roughgas::engine
