#include "scene/keys.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <limits>
#include <optional>

namespace roughgas {
namespace {

constexpr double kIntMax = static_cast<double>(std::numeric_limits<int>::max());
// Collisions per particle: bounded so N * c stays far inside uint64 for any int N.
constexpr double kMaxPerParticle = 1e9;

// Member <-> KeyValue: int keys travel as int64 (validated to fit the member's range).
KeyValue to_value(int x) {
  return std::int64_t{x};
}
KeyValue to_value(double x) {
  return x;
}
KeyValue to_value(bool x) {
  return x;
}
KeyValue to_value(std::uint64_t x) {
  return x;
}
void from_value(const KeyValue& v, int& x) {
  x = static_cast<int>(std::get<std::int64_t>(v));
}
void from_value(const KeyValue& v, double& x) {
  x = std::get<double>(v);
}
void from_value(const KeyValue& v, bool& x) {
  x = std::get<bool>(v);
}
void from_value(const KeyValue& v, std::uint64_t& x) {
  x = std::get<std::uint64_t>(v);
}

// Scene::*Part .*Member, e.g. member<&Scene::model, &engine::Model::r>().
template <auto Part, auto Member>
constexpr FieldAccess member() {
  return {[](const Scene& s) { return to_value((s.*Part).*Member); },
          [](Scene& s, const KeyValue& v) { from_value(v, (s.*Part).*Member); }};
}

// A key of an optional driving table. Reading an absent table gives the defaults (for the
// reference table); writing one is not done (the table is engaged first).
template <auto Table, auto Member>
constexpr FieldAccess driving() {
  return {[](const Scene& s) {
            const std::optional<engine::Driving>& d = s.model.*Table;
            return to_value(d ? *d.*Member : engine::Driving{}.*Member);
          },
          [](Scene& s, const KeyValue& v) {
            if (std::optional<engine::Driving>& d = s.model.*Table) from_value(v, *d.*Member);
          }};
}

template <auto Table>
constexpr TableAccess driving_table() {
  return {[](const Scene& s) { return (s.model.*Table).has_value(); },
          [](Scene& s) {
            if (!(s.model.*Table)) (s.model.*Table).emplace();
          }};
}

constexpr FieldAccess kHistogramField = {
    [](const Scene& s) {
      std::vector<std::string> h;
      if (s.observe.hist_omega) h.emplace_back("omega");
      if (s.observe.hist_v) h.emplace_back("v");
      return KeyValue{std::move(h)};
    },
    [](Scene& s, const KeyValue& v) {
      const auto& h = std::get<std::vector<std::string>>(v);
      s.observe.hist_omega = std::find(h.begin(), h.end(), "omega") != h.end();
      s.observe.hist_v = std::find(h.begin(), h.end(), "v") != h.end();
    }};

constexpr FieldAccess kPhaseField = {
    [](const Scene& s) {
      return KeyValue{std::string(kPhaseNames[static_cast<std::size_t>(s.observe.phase)])};
    },
    [](Scene& s, const KeyValue& v) {
      const auto& name = std::get<std::string>(v);
      const auto it = std::find(kPhaseNames.begin(), kPhaseNames.end(), name);
      s.observe.phase = static_cast<SnapshotPhase>(it - kPhaseNames.begin());
    }};

constexpr FieldAccess kTargetField = {
    [](const Scene& s) {
      std::vector<std::string> t;
      for (const auto& x : s.run.target) t.push_back(target_text(x));
      return KeyValue{std::move(t)};
    },
    [](Scene& s, const KeyValue& v) {
      s.run.target.clear();
      for (const auto& text : std::get<std::vector<std::string>>(v)) {
        Target t;
        if (parse_target(text, t).empty()) s.run.target.push_back(t);
      }
    }};

// A key of [observe.trajectory]; reading it absent gives the defaults.
template <auto Member>
constexpr FieldAccess trajectory() {
  return {[](const Scene& s) {
            const auto& t = s.observe.trajectory;
            return to_value(t ? *t.*Member : TrajectoryParams{}.*Member);
          },
          [](Scene& s, const KeyValue& v) {
            if (auto& t = s.observe.trajectory) from_value(v, *t.*Member);
          }};
}

constexpr TableAccess kTrajectoryTable = {
    [](const Scene& s) { return s.observe.trajectory.has_value(); },
    [](Scene& s) {
      if (!s.observe.trajectory) s.observe.trajectory.emplace();
    }};

using enum KeyType;
using engine::Model;

// THE key table. Ranges here are the only place validation looks; defaults come from
// Scene's default member values. Order = file order of scene_to_toml and the README.
// An observable's switch under [observe]: key, meaning and aliases from its registry row.
template <structure::Observable O>
constexpr KeySpec observe_switch() {
  constexpr const structure::ObservableSpec& o = structure::spec_of(O);
  return KeySpec{.key = o.key,
                 .type = KeyType::boolean,
                 .field = {[](const Scene& s) { return to_value(s.observe.observables.has(O)); },
                           [](Scene& s, const KeyValue& v) {
                             s.observe.observables.set(O, std::get<bool>(v));
                           }},
                 .presence = o.written_when_off ? TableAccess{} : TableAccess{[](const Scene& s) {
                   return s.observe.observables.has(O);
                 }},
                 .meaning = o.meaning,
                 .aliases = o.aliases};
}

constexpr std::array kKeys = {
    KeySpec{.key = "system", .type = table, .required = true, .meaning = "the gas of rough disks"},
    KeySpec{.key = "system.N",
            .type = integer,
            .required = true,
            .min = 2,
            .max = kIntMax,
            .show_max = false,
            .field = member<&Scene::model, &Model::N>(),
            .meaning = "number of disks",
            .aliases = "n particles number count"},
    KeySpec{.key = "system.dimension",
            .type = integer,
            .min = 2,
            .max = 3,
            .field = member<&Scene::model, &Model::dimension>(),
            .presence = {[](const Scene& s) { return s.model.dimension != 2; }},
            .meaning = "2: disks in a periodic square, spins about z; 3: spheres in a periodic "
                       "cube, spins as 3-vectors",
            .aliases = "dim d dimensions 3d"},
    KeySpec{.key = "system.area_fraction",
            .type = real,
            .required = true,
            .min = kMinAreaFraction,
            .max = kMaxPreparableAreaFraction,
            .packing_limits = true,
            .dimension = 2,
            .instead = "system.volume_fraction",
            .field = member<&Scene::model, &Model::area_fraction>(),
            .presence = {[](const Scene& s) { return s.model.dimension == 2; }},
            .meaning = "ν = N π a² / L² (a = 1); ν ≥ π/(2√3) ≈ 0.9069 cannot exist, ν > 0.85 "
                       "cannot be prepared by the lattice start (nor, for N < 141, ν above "
                       "what it reaches at that N: the error says)",
            .aliases = "nu phi density packing_fraction fraction"},
    KeySpec{.key = "system.volume_fraction",
            .type = real,
            .required = true,
            .min = kMinAreaFraction,
            .max = engine::kFreezing3,
            .dimension = 3,
            .instead = "system.area_fraction",
            .field = member<&Scene::model, &Model::volume_fraction>(),
            .presence = {[](const Scene& s) { return s.model.dimension == 3; }},
            .meaning = "dimension 3: φ = N (4/3) π a³ / L³ (a = 1); the fluid up to freezing, "
                       "φ ≈ 0.494, which the lattice start prepares at every N ≥ 64 (3D needs "
                       "N ≥ 64)",
            .aliases = "phi density packing_fraction fraction volume"},
    KeySpec{
        .key = "system.q",
        .type = real,
        .min = kMinInertia,
        .max = 1,
        .field = member<&Scene::model, &Model::q>(),
        .meaning = "moment of inertia I = q M a² (2/5 solid spheres, 1/2 disks, 2/3 hollow shells)",
        .aliases = "inertia moment"},
    KeySpec{.key = "collision", .type = table, .required = true, .meaning = "the collision rule"},
    KeySpec{.key = "collision.r",
            .type = real,
            .required = true,
            .min = 0,
            .max = 1,
            .field = member<&Scene::model, &Model::r>(),
            .meaning = "normal restitution",
            .aliases = "e e_n en restitution normal"},
    KeySpec{.key = "collision.r_t",
            .type = real,
            .required = true,
            .min = -1,
            .max = 1,
            .field = member<&Scene::model, &Model::r_t>(),
            .meaning = "tangential restitution: −1 smooth … +1 perfectly rough",
            .aliases = "rt beta e_t et tangential roughness"},
    KeySpec{.key = "collision.tc",
            .type = real,
            .min = 0,
            .max = 1e12,
            .field = member<&Scene::model, &Model::tc>(),
            .meaning = "TC-model duration against inelastic collapse; 0 turns the TC model off",
            .aliases = "t_c tcmodel"},
    KeySpec{.key = "driving",
            .type = table,
            .heading = false,
            .presence = {[](const Scene& s) {
              return s.model.rotational.has_value() || s.model.translational.has_value();
            }},
            .meaning =
                "holds the driving tables below; a driving table that is absent is not simulated"},
    KeySpec{.key = "driving.rotational",
            .type = table,
            .presence = driving_table<&Model::rotational>(),
            .meaning = "spin kicks every 1/f_dr: ω += ξ, var ξ = T_dr/q (H_dr = f_dr T_dr)",
            .aliases = "rotation spin"},
    KeySpec{.key = "driving.rotational.f_dr",
            .type = real,
            .min = 1e-12,
            .max = 1e12,
            .field = driving<&Model::rotational, &engine::Driving::f_dr>(),
            .meaning = "kicks per unit time",
            .aliases = "f frequency rate"},
    KeySpec{.key = "driving.rotational.T_dr",
            .type = real,
            .min = 1e-12,
            .max = 1e12,
            .field = driving<&Model::rotational, &engine::Driving::T_dr>(),
            .meaning = "mean rise of T_rot per kick",
            .aliases = "t temperature"},
    KeySpec{.key = "driving.translational",
            .type = table,
            .presence = driving_table<&Model::translational>(),
            .meaning = "velocity kicks every 1/f_dr: v += ξ, var ξ_x = T_dr (zero net momentum)",
            .aliases = "translation velocity"},
    KeySpec{.key = "driving.translational.f_dr",
            .type = real,
            .min = 1e-12,
            .max = 1e12,
            .field = driving<&Model::translational, &engine::Driving::f_dr>(),
            .meaning = "kicks per unit time",
            .aliases = "f frequency rate"},
    KeySpec{.key = "driving.translational.T_dr",
            .type = real,
            .min = 1e-12,
            .max = 1e12,
            .field = driving<&Model::translational, &engine::Driving::T_dr>(),
            .meaning = "mean rise of T_tr per kick",
            .aliases = "t temperature"},
    KeySpec{.key = "initial",
            .type = table,
            .presence = {[](const Scene& s) { return s.initial_given; },
                         [](Scene& s) { s.initial_given = true; }},
            .meaning = "initial temperatures; absent: start at the mean-field steady state (T = 1 "
                       "where none exists); a key missing from a present table is 1",
            .aliases = "init start"},
    KeySpec{.key = "initial.T_tr",
            .type = real,
            .min = 1e-12,
            .max = 1e12,
            .field = member<&Scene::model, &Model::T_tr0>(),
            .meaning = "initial translational temperature (Maxwellian velocities)",
            .aliases = "ttr t_trans"},
    KeySpec{.key = "initial.T_rot",
            .type = real,
            .min = 1e-12,
            .max = 1e12,
            .field = member<&Scene::model, &Model::T_rot0>(),
            .meaning = "initial rotational temperature (Gaussian spins)",
            .aliases = "trot t_spin"},
    KeySpec{.key = "initial.configuration",
            .type = path,
            .field = {[](const Scene& s) { return KeyValue{s.initial_configuration}; },
                      [](Scene& s, const KeyValue& v) {
                        s.initial_configuration = std::get<std::string>(v);
                      }},
            .presence = {[](const Scene& s) { return !s.initial_configuration.empty(); }},
            .meaning = "extended-XYZ file (as snapshot.xyz) every replica starts from: positions, "
                       "and velocities and spins when it has them (2D; docs/untrusted-input.md)",
            .aliases = "xyz snapshot file start positions"},
    KeySpec{.key = "run", .type = table, .meaning = "how to run"},
    KeySpec{.key = "run.replicas",
            .type = integer,
            .min = 1,
            .max = kIntMax,
            .show_max = false,
            .field = member<&Scene::run, &RunParams::replicas>(),
            .meaning = "independent replicas (the ensemble)",
            .aliases = "replica copies ensemble"},
    KeySpec{.key = "run.seed",
            .type = seed,
            .min = 0,
            .max = kSeedMax,
            .show_max = false,
            .field = member<&Scene::run, &RunParams::seed>(),
            .meaning =
                "base seed, an integer or a decimal string up to 2^64−1; replica k gets stream k",
            .aliases = "random rng"},
    KeySpec{.key = "run.equilibrate",
            .type = real,
            .min = 0,
            .max = kMaxPerParticle,
            .field = member<&Scene::run, &RunParams::equilibrate>(),
            .meaning = "collisions per particle discarded as transient",
            .aliases = "transient warmup burnin"},
    KeySpec{.key = "run.sample",
            .type = real,
            .min = 0,
            .max = kMaxPerParticle,
            .min_open = true,
            .field = member<&Scene::run, &RunParams::sample>(),
            .meaning = "collisions per particle sampled",
            .aliases = "collisions span"},
    KeySpec{.key = "run.samples",
            .type = integer,
            .min = 4,
            .max = kIntMax,
            .show_max = false,
            .field = member<&Scene::run, &RunParams::samples>(),
            .meaning = "sampling instants over the sampled span",
            .aliases = "nsamples instants"},
    KeySpec{.key = "run.target",
            .type = targets,
            .field = kTargetField,
            .meaning = "target errors, e.g. [\"alpha_omega=0.06\", \"R=1%\"]: the ensemble grows "
                       "in batches of run.replicas until each is met (empty: a fixed ensemble)",
            .aliases = "targets goal error"},
    KeySpec{.key = "run.max_replicas",
            .type = integer,
            .min = 1,
            .max = kIntMax,
            .show_max = false,
            .field = member<&Scene::run, &RunParams::max_replicas>(),
            .meaning = "at most this many replicas while growing toward run.target",
            .aliases = "maxreplicas cap budget"},
    KeySpec{.key = "observe", .type = table, .meaning = "what to measure"},
    KeySpec{.key = "observe.histograms",
            .type = histograms,
            .field = kHistogramField,
            .meaning = "histograms to accumulate: \"omega\" (ω_z/σ_ω), \"v\" (v_x and v_y over "
                       "σ_v); \"omega\" is skipped when the scene has no rotation",
            .aliases = "histogram hist"},
    KeySpec{.key = "observe.bins",
            .type = integer,
            .min = 2,
            .max = 100000,
            .field = member<&Scene::observe, &ObserveParams::bins>(),
            .meaning = "bins per histogram",
            .aliases = "nbins"},
    KeySpec{.key = "observe.range",
            .type = real,
            .min = 0,
            .max = 1e6,
            .min_open = true,
            .field = member<&Scene::observe, &ObserveParams::range>(),
            .meaning = "histograms span [−range, range] in units of each snapshot's σ",
            .aliases = "span width"},
    KeySpec{.key = "observe.snapshot",
            .type = boolean,
            .field = member<&Scene::observe, &ObserveParams::snapshot>(),
            .meaning = "keep the final configuration of replica 0 (the snapshot figure)",
            .aliases = "configuration final"},
    KeySpec{.key = "observe.particle_files",
            .type = boolean,
            .field = member<&Scene::observe, &ObserveParams::particle_files>(),
            .meaning = "also write that configuration as snapshot.xyz and fig1_snapshot.csv",
            .aliases = "xyz particles files"},
    KeySpec{.key = "observe.phase",
            .type = choice,
            .field = kPhaseField,
            .meaning = "when snapshots are taken within the kick interval: \"time\" (uniform "
                       "over the phase: time averages), \"after_kick\", \"before_kick\", "
                       "\"mid\" (half-way between kicks)",
            .aliases = "snapshot_phase kick_phase sampling",
            .choices = kPhaseNames},
    observe_switch<structure::Observable::structure>(),
    observe_switch<structure::Observable::velocity_correlations>(),
    observe_switch<structure::Observable::autocorrelation>(),
    observe_switch<structure::Observable::collisions>(),
    observe_switch<structure::Observable::msd>(),
    KeySpec{
        .key = "observe.bootstrap",
        .type = integer,
        .min = 0,
        .max = 1000000,
        .field = member<&Scene::observe, &ObserveParams::bootstrap>(),
        .meaning =
            "bootstrap resamples over replicas for the fitted exponents (0: Hessian error only)",
        .aliases = "resamples nboot"},
    KeySpec{.key = "observe.trajectory",
            .type = table,
            .presence = kTrajectoryTable,
            .meaning = "write a multi-frame extended XYZ movie (absent: none)"},
    KeySpec{.key = "observe.trajectory.every",
            .type = real,
            .min = 0,
            .max = kMaxPerParticle,
            .min_open = true,
            .show_max = false,
            .field = trajectory<&TrajectoryParams::every>(),
            .meaning = "collisions per particle between frames",
            .aliases = "interval stride"},
    KeySpec{.key = "observe.trajectory.frames",
            .type = integer,
            .min = 1,
            .max = 100000,
            .field = trajectory<&TrajectoryParams::frames>(),
            .meaning = "frames written per replica",
            .aliases = "nframes count"},
    KeySpec{.key = "observe.trajectory.replicas",
            .type = integer,
            .min = 1,
            .max = kIntMax,
            .show_max = false,
            .field = trajectory<&TrajectoryParams::replicas>(),
            .meaning = "the first this many replicas write a trajectory",
            .aliases = "which"},
};

// Every leaf reads and writes its member; tables have no member.
constexpr bool table_is_complete() {
  for (const auto& k : kKeys)
    if (k.is_table() ? (k.field.get || k.field.set) : (!k.field.get || !k.field.set)) return false;
  return true;
}
static_assert(table_is_complete());

}  // namespace

std::span<const KeySpec> scene_keys() {
  return kKeys;
}

const KeySpec* find_scene_key(std::string_view dotted) {
  for (const auto& k : kKeys)
    if (k.key == dotted) return &k;
  return nullptr;
}

std::string parse_target(std::string_view text, Target& out) {
  const auto eq = text.find('=');
  if (eq == std::string_view::npos) return "expected KEY=ERROR, e.g. alpha_omega=0.06 or R=1%";
  const auto trim = [](std::string_view v) {
    while (!v.empty() && v.front() == ' ') v.remove_prefix(1);
    while (!v.empty() && v.back() == ' ') v.remove_suffix(1);
    return v;
  };
  const std::string_view key = trim(text.substr(0, eq));
  std::string_view err = trim(text.substr(eq + 1));
  if (std::find(kTargetNames.begin(), kTargetNames.end(), key) == kTargetNames.end()) {
    std::string allowed;
    for (auto n : kTargetNames) allowed += (allowed.empty() ? "" : ", ") + std::string(n);
    return "unknown observable \"" + std::string(key.substr(0, 40)) + "\": allowed " + allowed;
  }
  const bool relative = !err.empty() && err.back() == '%';
  if (relative) err.remove_suffix(1);
  double e = 0;
  const auto res = std::from_chars(err.data(), err.data() + err.size(), e);
  if (err.empty() || res.ec != std::errc{} || res.ptr != err.data() + err.size() ||
      !std::isfinite(e) || e <= 0 || (relative && e >= 100))
    return "error must be a number > 0 (a percentage 0 < p < 100 with %)";
  out = Target{std::string(key), e, relative};
  return "";
}

std::string target_text(const Target& t) {
  char buf[32];
  const auto res = std::to_chars(buf, buf + sizeof buf, t.error);
  return t.key + "=" + std::string(buf, res.ptr) + (t.relative ? "%" : "");
}

bool key_present(const Scene& s, const KeySpec& k) {
  const KeySpec* t = &k;
  // A leaf with a presence of its own (a new [observe] switch): written only when on.
  if (!k.is_table() && k.presence.present && !k.presence.present(s)) return false;
  if (!k.is_table()) {
    const auto dot = k.key.rfind('.');
    t = dot == std::string_view::npos ? nullptr : find_scene_key(k.key.substr(0, dot));
  }
  return !t || !t->presence.present || t->presence.present(s);
}

}  // namespace roughgas
