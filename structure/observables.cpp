#include "structure/observables.hpp"

#include <stdexcept>

#include "serial/bytes.hpp"

namespace roughgas::structure {

void StructureData::start(const Requests& q, double L, double rate, double T_tr, double t0) {
  if (q.on.has(Observable::structure)) {
    g.emplace();
    // S(k), number fluctuations and clusters are 2D (disks, squares); spheres get g(r) alone.
    if (q.dimension == 2) {
      S.emplace();
      nf.emplace(L);
      clusters.emplace();
    }
  }
  if (q.on.has(Observable::velocity_correlations)) vcorr.emplace();
  if (q.on.has(Observable::autocorrelation) && rate > 0) acf.emplace(1.0 / rate);
  if (q.on.has(Observable::collisions)) coll.emplace(T_tr > 0 ? T_tr : 1.0);
  if (q.on.has(Observable::msd) && rate > 0) msd.emplace(1.0 / rate);
  if (q.trajectory_frames > 0 && rate > 0)
    trajectory.emplace(t0, q.trajectory_every / rate, q.trajectory_frames);
}

void StructureData::add_snapshot(const engine::Snapshot& s) {
  if (g) g->add(s);
  if (S) S->add(s);
  if (nf) nf->add(s);
  if (clusters) clusters->add(s);
  if (vcorr) vcorr->add(s);
  if (acf && !acf->active()) acf->begin(s);
  if (msd && !msd->active()) msd->begin(s);
  if (coll) coll->mark();
  at_stop(s);  // a lag or a frame due at this same instant
}

void StructureData::at_stop(const engine::Snapshot& s) {
  if (acf && acf->active() && s.time >= acf->next_time()) acf->record(s);
  if (msd && msd->active() && s.time >= msd->next_time()) msd->record(s);
  if (trajectory && s.time >= trajectory->next_time()) trajectory->record(s);
}

void StructureData::finish() {
  if (acf) acf->drop_window();
  if (msd) msd->drop_window();
}

void write(ByteWriter& w, const BinnedSeries& b) {
  w.put(b.n);
  w.put_vector(b.sum);
  w.put_vector(b.sum2);
}
BinnedSeries read_binned(ByteReader& r) {
  BinnedSeries b;
  b.n = r.get<std::uint64_t>();
  b.sum = r.get_vector<double>();
  b.sum2 = r.get_vector<double>();
  if (b.sum.size() != b.sum2.size()) throw std::runtime_error("bad binned series");
  return b;
}

namespace {

template <class T>
std::optional<T> read_opt(ByteReader& r, T (*f)(ByteReader&)) {
  if (!r.get<std::uint8_t>()) return std::nullopt;
  return f(r);
}
template <class T, class F>
void write_opt(ByteWriter& w, const std::optional<T>& v, F&& f) {
  w.put<std::uint8_t>(v.has_value());
  if (v) f(*v);
}

void expect(bool ok) {
  if (!ok) throw std::runtime_error("bad structure data");
}

}  // namespace

void write(ByteWriter& w, const StructureData& d) {
  write_opt(w, d.g, [&](const PairCorrelation& g) {
    write(w, g.curve());
    w.put_vector(g.contact_series());
  });
  write_opt(w, d.S, [&](const StructureFactor& s) {
    write(w, s.curve());
    w.put_vector(s.kmin_series());
  });
  write_opt(w, d.nf, [&](const NumberFluctuations& n) {
    w.put_vector(n.divisions());
    write(w, n.curve());
  });
  write_opt(w, d.clusters, [&](const ContactClusters& c) {
    w.put_vector(c.counts());
    w.put_vector(c.mean_size_series());
    w.put_vector(c.largest_series());
  });
  write_opt(w, d.vcorr, [&](const VelocityCorrelations& v) {
    write(w, v.longitudinal());
    write(w, v.transverse());
    write(w, v.spin());
  });
  write_opt(w, d.acf, [&](const Autocorrelation& a) {
    w.put(a.tau_);
    w.put(a.t0_);
    w.put<std::uint64_t>(a.next_);
    for (const auto* v : {&a.ref_vx_, &a.ref_vy_, &a.ref_w_, &a.cur_v_, &a.cur_w_})
      w.put_vector(*v);
    write(w, a.v_);
    write(w, a.w_);
  });
  write_opt(w, d.coll, [&](const CollisionStatistics& c) {
    w.put(c.log_.bin_width);
    w.put_vector(c.log_.counts);
    w.put(c.log_.overflow);
    w.put(c.log_.n);
    w.put(c.log_.sum);
    w.put(c.log_.sum2);
    w.put<std::uint8_t>(c.open_);
    w.put(c.n0_);
    w.put(c.sum0_);
    w.put(c.sum20_);
    for (const auto* v : {&c.un_mean_, &c.un2_mean_, &c.count_}) w.put_vector(*v);
  });
  write_opt(w, d.msd, [&](const MeanSquaredDisplacement& m) {
    w.put(m.tau_);
    w.put(m.t0_);
    w.put<std::uint64_t>(m.next_);
    for (const auto* v : {&m.ref_x_, &m.ref_y_, &m.cur_}) w.put_vector(*v);
    write(w, m.msd_);
  });
  write_opt(w, d.trajectory, [&](const TrajectoryRecorder& t) {
    w.put(t.t0_);
    w.put(t.dt_);
    w.put<std::int32_t>(t.wanted_);
    w.put<std::uint64_t>(t.frames_.size());
    for (const auto& f : t.frames_) {
      w.put(f.time);
      w.put(f.box);
      w.put_vector(f.id);
      for (const auto* v : {&f.x, &f.y, &f.vx, &f.vy, &f.omega}) w.put_vector(*v);
    }
  });
}

StructureData read_structure(ByteReader& r) {
  StructureData d;
  d.g = read_opt<PairCorrelation>(r, [](ByteReader& r) {
    PairCorrelation g;
    g.curve() = read_binned(r);
    g.contact_series() = r.get_vector<double>();
    expect(g.curve().bins() == PairCorrelation::bins());
    return g;
  });
  d.S = read_opt<StructureFactor>(r, [](ByteReader& r) {
    StructureFactor s;
    const auto bins = s.curve().bins();
    s.curve() = read_binned(r);
    s.kmin_series() = r.get_vector<double>();
    expect(s.curve().bins() == bins);
    return s;
  });
  d.nf = read_opt<NumberFluctuations>(r, [](ByteReader& r) {
    NumberFluctuations n;
    n.divisions() = r.get_vector<int>();
    n.curve() = read_binned(r);
    expect(n.curve().bins() == n.divisions().size());
    return n;
  });
  d.clusters = read_opt<ContactClusters>(r, [](ByteReader& r) {
    ContactClusters c;
    c.counts() = r.get_vector<std::uint64_t>();
    c.mean_size_series() = r.get_vector<double>();
    c.largest_series() = r.get_vector<double>();
    expect(c.counts().size() == ContactClusters::kSizes + 1);
    return c;
  });
  d.vcorr = read_opt<VelocityCorrelations>(r, [](ByteReader& r) {
    VelocityCorrelations v;
    v.longitudinal() = read_binned(r);
    v.transverse() = read_binned(r);
    v.spin() = read_binned(r);
    expect(v.longitudinal().bins() == VelocityCorrelations::bins() &&
           v.transverse().bins() == VelocityCorrelations::bins());
    return v;
  });
  d.acf = read_opt<Autocorrelation>(r, [](ByteReader& r) {
    Autocorrelation a(r.get<double>());
    a.t0_ = r.get<double>();
    a.next_ = static_cast<std::size_t>(r.get<std::uint64_t>());
    for (auto* v : {&a.ref_vx_, &a.ref_vy_, &a.ref_w_, &a.cur_v_, &a.cur_w_})
      *v = r.get_vector<double>();
    a.v_ = read_binned(r);
    a.w_ = read_binned(r);
    expect(a.next_ <= a.lags_.size() && a.v_.bins() == a.lags_.size() &&
           (a.next_ == 0 || a.cur_v_.size() == a.lags_.size()));
    return a;
  });
  d.coll = read_opt<CollisionStatistics>(r, [](ByteReader& r) {
    CollisionStatistics c;
    c.log_.bin_width = r.get<double>();
    c.log_.counts = r.get_vector<std::uint64_t>();
    c.log_.overflow = r.get<std::uint64_t>();
    c.log_.n = r.get<std::uint64_t>();
    c.log_.sum = r.get<double>();
    c.log_.sum2 = r.get<double>();
    c.open_ = r.get<std::uint8_t>() != 0;
    c.n0_ = r.get<std::uint64_t>();
    c.sum0_ = r.get<double>();
    c.sum20_ = r.get<double>();
    for (auto* v : {&c.un_mean_, &c.un2_mean_, &c.count_}) *v = r.get_vector<double>();
    return c;
  });
  d.msd = read_opt<MeanSquaredDisplacement>(r, [](ByteReader& r) {
    MeanSquaredDisplacement m(r.get<double>());
    m.t0_ = r.get<double>();
    m.next_ = static_cast<std::size_t>(r.get<std::uint64_t>());
    for (auto* v : {&m.ref_x_, &m.ref_y_, &m.cur_}) *v = r.get_vector<double>();
    m.msd_ = read_binned(r);
    expect(m.next_ <= m.lags_.size() && m.msd_.bins() == m.lags_.size() &&
           m.ref_x_.size() == m.ref_y_.size() && (m.next_ == 0 || m.cur_.size() == m.lags_.size()));
    return m;
  });
  d.trajectory = read_opt<TrajectoryRecorder>(r, [](ByteReader& r) {
    TrajectoryRecorder t;
    t.t0_ = r.get<double>();
    t.dt_ = r.get<double>();
    t.wanted_ = r.get<std::int32_t>();
    const auto n = r.get<std::uint64_t>();
    expect(n <= 1'000'000);
    for (std::uint64_t k = 0; k < n; ++k) {
      TrajectoryFrame f;
      f.time = r.get<double>();
      f.box = r.get<double>();
      f.id = r.get_vector<std::int32_t>();
      for (auto* v : {&f.x, &f.y, &f.vx, &f.vy, &f.omega}) *v = r.get_vector<float>();
      t.frames_.push_back(std::move(f));
    }
    return t;
  });
  return d;
}

}  // namespace roughgas::structure
