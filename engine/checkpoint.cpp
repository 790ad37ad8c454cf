#include "engine/checkpoint.hpp"

#include <cstdint>
#include <cstring>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>

#include "engine/initial_state.hpp"
#include "serial/bytes.hpp"

namespace roughgas::engine {
namespace {

constexpr std::string_view kMagic = "roughgas-engine";
// Dimension 3: the same payload with 3D records, the volume fraction in the area fraction's
// place; its own magic so neither loader takes the other's bytes.
constexpr std::string_view kMagic3 = "roughgas-engine-3d";
template <int D>
constexpr std::string_view magic_of() {
  return D == 2 ? kMagic : kMagic3;
}
// 3: current events only (calendar queue), own framing with FNV-1a.
// 4: serial/ framing (CRC-32), same payload.
// 5: the running energies and their time integrals (Counters::E_tr_dt, E_rot_dt).
constexpr std::uint32_t kVersion = 5;
// Versions up to 3 began with these 8 bytes and a 32-bit version.
constexpr char kOldMagic[8] = {'R', 'G', 'A', 'S', 'E', 'N', 'G', '1'};

[[noreturn]] void fail(const std::string& what) {
  throw std::runtime_error(what);
}

void put_driving(ByteWriter& w, const std::optional<Driving>& d) {
  w.put(static_cast<std::uint8_t>(d.has_value()));
  w.put(d ? d->f_dr : 0.0);
  w.put(d ? d->T_dr : 0.0);
}
std::optional<Driving> get_driving(ByteReader& r) {
  const auto has = r.get<std::uint8_t>();
  Driving d;
  d.f_dr = r.get<double>();
  d.T_dr = r.get<double>();
  if (has > 1) fail("bad flag");
  return has ? std::optional<Driving>(d) : std::nullopt;
}

// An array of exactly `expect` elements.
template <class T>
void get_array(ByteReader& r, std::vector<T>& v, std::size_t expect) {
  v = r.get_vector<T>();
  if (v.size() != expect) fail("array size mismatch");
}

// Refuses what is not a checkpoint of this version, naming the version it is.
void check_version(std::span<const std::byte> in, std::string_view magic = kMagic) {
  if (in.size() >= sizeof kOldMagic + 4 &&
      std::memcmp(in.data(), kOldMagic, sizeof kOldMagic) == 0) {
    std::uint32_t v;
    std::memcpy(&v, in.data() + sizeof kOldMagic, sizeof v);
    fail("unknown version " + std::to_string(v) + " (this engine reads version " +
         std::to_string(kVersion) + ")");
  }
  ByteReader r(in);
  try {
    if (r.get_string() != magic) return;  // unframe says what is wrong
  } catch (const std::runtime_error&) {
    return;
  }
  const auto v = r.get<std::uint32_t>();
  if (v != kVersion)
    fail("unknown version " + std::to_string(v) + " (this engine reads version " +
         std::to_string(kVersion) + ")");
}

template <int D>
StateT<D> read(std::span<const std::byte> payload) {
  using P = typename StateT<D>::P;
  using Grid = typename StateT<D>::Grid;
  ByteReader r(payload);
  Model m;
  m.N = r.get<int>();
  if constexpr (D == 3) {
    m.dimension = 3;
    m.volume_fraction = r.get<double>();
  } else {
    m.area_fraction = r.get<double>();
  }
  m.q = r.get<double>();
  m.r = r.get<double>();
  m.r_t = r.get<double>();
  m.tc = r.get<double>();
  m.rotational = get_driving(r);
  m.translational = get_driving(r);
  m.T_tr0 = r.get<double>();
  m.T_rot0 = r.get<double>();
  try {
    validate(m);
  } catch (const std::invalid_argument& e) {
    fail(e.what());
  }
  const auto seed = r.get<std::uint64_t>();
  const auto stream = r.get<std::uint64_t>();
  StateT<D> s(m, seed, stream);
  if (r.get<int>() != s.grid.nc) fail("geometry mismatch");
  const auto n = static_cast<std::size_t>(s.N);
  get_array(r, s.p, n);
  get_array(r, s.omega, s.rot ? s.kSpin * n : 0);
  get_array(r, s.tlast, m.tc > 0.0 ? n : 0);
  get_array(r, s.grid.slots, s.grid.ncells() * static_cast<std::size_t>(s.grid.K));
  get_array(r, s.grid.occ, s.grid.ncells());
  const std::vector<Event> events = r.get_vector<Event>();
  if (events.size() > n) fail("array size mismatch");
  for (double* v : {&s.now, &s.off_hi, &s.off_lo, &s.time_abs, &s.next_rot, &s.next_tr,
                    &s.diss_comp, &s.inj_comp, &s.guard_t0, &s.guard_eps, &s.E_tr, &s.E_rot,
                    &s.e_mark, &s.itr, &s.irot, &s.itr_comp, &s.irot_comp})
    *v = r.get<double>();
  for (std::uint64_t* v : {&s.events_since_rebase, &s.rot_kicks, &s.tr_kicks, &s.events, &s.stale,
                           &s.rebases, &s.renumbers, &s.guard_n})
    *v = r.get<std::uint64_t>();
  s.counters = r.get<Counters>();
  // Optional tails, absent when unused (so a checkpoint of a run without them has the bytes
  // it had before they existed): the stable ids, once the engine has renumbered (empty:
  // identity), then the periodic images when tracked (engine/state.hpp, Image).
  if (!r.done()) {
    s.id = r.get_vector<std::int32_t>();
    if (!s.id.empty() && s.id.size() != n) fail("array size mismatch");
    std::vector<std::uint8_t> hit(n, 0);
    for (std::int32_t v : s.id) {
      if (v < 0 || static_cast<std::size_t>(v) >= n || hit[static_cast<std::size_t>(v)]++)
        fail("bad id list");
    }
  }
  if (!r.done()) get_array(r, s.image, n);
  if (!r.done()) fail("trailing bytes");

  // Structural validation so a corrupt-but-checksummed file cannot cause out-of-range access.
  const auto nn = static_cast<std::int32_t>(n);
  for (std::size_t k = 0; k < events.size(); ++k) {
    const Event& e = events[k];
    if (e.id < 0 || e.id >= nn || (k > 0 && events[k - 1].id >= e.id)) fail("bad event list");
    if ((e.tag & kKindMask) > 2 * D || !s.is_current(e) || !(e.t >= s.now) || !(e.t < kInf))
      fail("bad event");
    const P& q = s.p[static_cast<std::size_t>(e.id)];
    if ((e.tag & kKindMask) == 0 && (q.col_partner < 0 || q.col_partner == e.id || e.t != q.col_t))
      fail("bad event");
  }
  for (const P& q : s.p) {
    if (Grid::cx_of(q.cell) >= s.grid.nc || Grid::cy_of(q.cell) >= s.grid.nc) fail("bad cell");
    if constexpr (D == 3) {
      if (Grid::cz_of(q.cell) >= s.grid.nc) fail("bad cell");
    }
    if (q.col_partner < -1 || q.col_partner >= nn) fail("bad event");
  }
  const Grid& g = s.grid;
  std::size_t listed = 0;
  std::vector<std::uint8_t> seen(n, 0);
  for (std::size_t c = 0; c < g.ncells(); ++c) {
    if (static_cast<int>(g.occ[c]) > g.K) fail("bad cell");
    for (int m = 0; m < g.K; ++m) {
      const std::int32_t j = g.slots[c * static_cast<std::size_t>(g.K) + m];
      if (m >= static_cast<int>(g.occ[c])) {
        if (j != -1) fail("bad cell");
        continue;
      }
      if (j < 0 || j >= nn || seen[static_cast<std::size_t>(j)] ||
          g.lin(s.p[static_cast<std::size_t>(j)].cell) != c)
        fail("bad cell");
      seen[static_cast<std::size_t>(j)] = 1;
      ++listed;
    }
  }
  if (listed != n) fail("bad cell list");
  s.cal.rebuild(events);
  return s;
}

template <int D>
void save(const StateT<D>& s, std::vector<std::byte>& out) {
  const auto events = s.current_events();  // computed once for both passes
  out = frame_written(magic_of<D>(), kVersion, [&](ByteWriter& w) {
    const Model& m = s.model;
    w.put(m.N);
    w.put(D == 3 ? m.volume_fraction : m.area_fraction);
    w.put(m.q);
    w.put(m.r);
    w.put(m.r_t);
    w.put(m.tc);
    put_driving(w, m.rotational);
    put_driving(w, m.translational);
    w.put(m.T_tr0);
    w.put(m.T_rot0);
    w.put(s.seed);
    w.put(s.stream);
    w.put(s.grid.nc);
    w.put_vector(s.p);
    w.put_vector(s.omega);
    w.put_vector(s.tlast);
    w.put_vector(s.grid.slots);
    w.put_vector(s.grid.occ);
    w.put_vector(events);
    for (double v : {s.now, s.off_hi, s.off_lo, s.time_abs, s.next_rot, s.next_tr, s.diss_comp,
                     s.inj_comp, s.guard_t0, s.guard_eps, s.E_tr, s.E_rot, s.e_mark, s.itr, s.irot,
                     s.itr_comp, s.irot_comp})
      w.put(v);
    for (std::uint64_t v : {s.events_since_rebase, s.rot_kicks, s.tr_kicks, s.events, s.stale,
                            s.rebases, s.renumbers, s.guard_n})
      w.put(v);
    w.put(s.counters);
    if (!s.id.empty() || !s.image.empty()) w.put_vector(s.id);
    if (!s.image.empty()) w.put_vector(s.image);
  });
}

}  // namespace

void save_checkpoint(const State& s, std::vector<std::byte>& out) {
  save<2>(s, out);
}
void save_checkpoint(const State3& s, std::vector<std::byte>& out) {
  save<3>(s, out);
}

State load_checkpoint(std::span<const std::byte> in) {
  try {
    check_version(in);
    return read<2>(unframe(kMagic, kVersion, in));
  } catch (const std::runtime_error& e) {
    throw std::runtime_error(std::string("checkpoint: ") + e.what());
  }
}

State3 load_checkpoint_3d(std::span<const std::byte> in) {
  try {
    check_version(in, kMagic3);
    return read<3>(unframe(kMagic3, kVersion, in));
  } catch (const std::runtime_error& e) {
    throw std::runtime_error(std::string("checkpoint: ") + e.what());
  }
}

bool is_checkpoint_3d(std::span<const std::byte> in) {
  ByteReader r(in);
  try {
    return r.get_string() == kMagic3;
  } catch (const std::runtime_error&) {
    return false;
  }
}

}  // namespace roughgas::engine
