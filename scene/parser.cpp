#include "scene/parser.hpp"

#include <algorithm>
#include <array>
#include <cctype>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <numbers>
#include <optional>
#include <set>
#include <sstream>
#include <system_error>
#include <variant>

#include <toml++/toml.h>
#include <nlohmann/json.hpp>

namespace roughgas::app {
namespace {

constexpr double kIntMax = static_cast<double>(std::numeric_limits<int>::max());
constexpr double kSeedMax = 18446744073709551615.0;  // uint64 max (as a bound, not exact)
// Collisions per particle: bounded so N * c stays far inside uint64 for any int N.
constexpr double kMaxPerParticle = 1e9;
constexpr std::size_t kMaxFileBytes = 16u << 20;  // a scene is a few hundred bytes

using enum KeyType;

// THE key table. Ranges here are the only place validation looks; defaults come from
// Scene's default member values. Order = file order of scene_to_toml and the README.
constexpr std::array kKeys = {
    KeySpec{"system", table, true, 0, 0, false, false, true, "the gas of rough disks"},
    KeySpec{"system.N", integer, true, 2, kIntMax, false, false, false, "number of disks",
            "n particles number count"},
    KeySpec{"system.area_fraction", real, true, 0, kMaxPreparableAreaFraction, true, false, true,
            "ν = N π a² / L² (a = 1); ν ≥ π/(2√3) ≈ 0.9069 cannot exist, ν > 0.85 cannot be "
            "prepared by the lattice start",
            "nu phi density packing_fraction fraction"},
    KeySpec{"system.q", real, false, 0, 1, true, false, true,
            "moment of inertia I = q M a² (2/5 solid spheres, 1/2 disks, 2/3 hollow shells)",
            "inertia moment"},
    KeySpec{"collision", table, true, 0, 0, false, false, true, "the collision rule"},
    KeySpec{"collision.r", real, true, 0, 1, false, false, true, "normal restitution",
            "e e_n en restitution normal"},
    KeySpec{"collision.r_t", real, true, -1, 1, false, false, true,
            "tangential restitution: −1 smooth … +1 perfectly rough",
            "rt beta e_t et tangential roughness"},
    KeySpec{"collision.tc", real, false, 0, 1e12, false, false, false,
            "TC-model duration against inelastic collapse; 0 turns the TC model off",
            "t_c tcmodel"},
    KeySpec{"driving", table, false, 0, 0, false, false, true,
            "holds the driving tables below; a driving table that is absent is not simulated"},
    KeySpec{"driving.rotational", table, false, 0, 0, false, false, true,
            "spin kicks every 1/f_dr: ω += ξ, var ξ = T_dr/q (H_dr = f_dr T_dr)", "rotation spin"},
    KeySpec{"driving.rotational.f_dr", real, false, 1e-12, 1e12, false, false, true,
            "kicks per unit time", "f frequency rate"},
    KeySpec{"driving.rotational.T_dr", real, false, 1e-12, 1e12, false, false, true,
            "mean rise of T_rot per kick", "t temperature"},
    KeySpec{"driving.translational", table, false, 0, 0, false, false, true,
            "velocity kicks every 1/f_dr: v += ξ, var ξ_x = T_dr (zero net momentum)",
            "translation velocity"},
    KeySpec{"driving.translational.f_dr", real, false, 1e-12, 1e12, false, false, true,
            "kicks per unit time", "f frequency rate"},
    KeySpec{"driving.translational.T_dr", real, false, 1e-12, 1e12, false, false, true,
            "mean rise of T_tr per kick", "t temperature"},
    KeySpec{"initial", table, false, 0, 0, false, false, true,
            "initial temperatures; absent: start at the mean-field steady state (T = 1 where "
            "none exists); a key missing from a present table is 1",
            "init start"},
    KeySpec{"initial.T_tr", real, false, 1e-12, 1e12, false, false, true,
            "initial translational temperature (Maxwellian velocities)", "ttr t_trans"},
    KeySpec{"initial.T_rot", real, false, 1e-12, 1e12, false, false, true,
            "initial rotational temperature (Gaussian spins)", "trot t_spin"},
    KeySpec{"run", table, false, 0, 0, false, false, true, "how to run"},
    KeySpec{"run.replicas", integer, false, 1, kIntMax, false, false, false,
            "independent replicas (the ensemble)", "replica copies ensemble"},
    KeySpec{"run.seed", seed, false, 0, kSeedMax, false, false, false,
            "base seed, an integer or a decimal string up to 2^64−1; replica k gets stream k",
            "random rng"},
    KeySpec{"run.equilibrate", real, false, 0, kMaxPerParticle, false, false, false,
            "collisions per particle discarded as transient", "transient warmup burnin"},
    KeySpec{"run.sample", real, false, 0, kMaxPerParticle, true, false, false,
            "collisions per particle sampled", "collisions span"},
    KeySpec{"run.samples", integer, false, 4, kIntMax, false, false, false,
            "sampling instants over the sampled span", "nsamples instants"},
    KeySpec{"observe", table, false, 0, 0, false, false, true, "what to measure"},
    KeySpec{"observe.histograms", histograms, false, 0, 0, false, false, true,
            "histograms to accumulate: \"omega\" (ω_z/σ_ω), \"v\" (v_x and v_y over σ_v); "
            "\"omega\" is skipped when the scene has no rotation",
            "histogram hist"},
    KeySpec{"observe.bins", integer, false, 2, 100000, false, false, true, "bins per histogram",
            "nbins"},
    KeySpec{"observe.range", real, false, 0, 1e6, true, false, false,
            "histograms span [−range, range] in units of each snapshot's σ", "span width"},
    KeySpec{"observe.snapshot", boolean, false, 0, 0, false, false, true,
            "keep the final configuration of replica 0", "configuration final"},
    KeySpec{"observe.bootstrap", integer, false, 0, 1000000, false, false, true,
            "bootstrap resamples over replicas for the fitted exponents (0: Hessian error only)",
            "resamples nboot"},
};

constexpr std::array<std::string_view, 2> kHistogramNames = {"omega", "v"};

// ---------------------------------------------------------------------------------------
// Formatting helpers

std::string format_double(double x) {
  if (std::isnan(x)) return "nan";
  if (std::isinf(x)) return x > 0 ? "inf" : "-inf";
  std::array<char, 64> buf{};
  auto res = std::to_chars(buf.data(), buf.data() + buf.size(), x);
  return std::string(buf.data(), res.ptr);
}

// A TOML float literal that reads back bit-identically.
std::string toml_double(double x) {
  std::string s = format_double(x);
  if (s.find_first_of(".eEn") == std::string::npos) s += ".0";
  return s;
}

// User text echoed in a message: bounded and quoted so the line stays readable.
std::string quote_text(std::string_view s) {
  constexpr std::size_t kMax = 60;
  std::string out = "\"";
  out += s.substr(0, kMax);
  if (s.size() > kMax) out += "...";
  out += '"';
  return out;
}

std::string bound_text(double v, KeyType type) {
  if (type == integer || type == seed) {
    if (v == kSeedMax) return "18446744073709551615";
    return std::to_string(static_cast<long long>(v));
  }
  return format_double(v);
}

// "0 <= r <= 1", "N >= 2"; full = also the sanity upper bound that is normally hidden.
std::string range_text(const KeySpec& k, bool full = false) {
  const std::string name(k.leaf());
  const std::string lo = bound_text(k.min, k.type);
  const std::string hi = bound_text(k.max, k.type);
  if (k.show_max || full)
    return lo + (k.min_open ? " < " : " <= ") + name + (k.max_open ? " < " : " <= ") + hi;
  return name + (k.min_open ? " > " : " >= ") + lo;
}

std::string type_text(const KeySpec& k) {
  switch (k.type) {
    case integer:
      return "an integer";
    case real:
      return "a number";
    case boolean:
      return "true or false";
    case seed:
      return "an integer";
    case histograms:
      return "an array of histogram names";
    case table:
      return "a table";
  }
  return "?";
}

// What the key expects, for "missing" and "wrong type" messages.
std::string expectation(const KeySpec& k) {
  switch (k.type) {
    case integer:
    case real:
    case seed:
      return type_text(k) + " " + range_text(k);
    case histograms:
      return "an array of strings out of \"omega\", \"v\"";
    case boolean:
      return "true or false";
    case table:
      return "a table";
  }
  return "?";
}

std::string node_type_name(const toml::node& n) {
  switch (n.type()) {
    case toml::node_type::string:
      return "a string";
    case toml::node_type::integer:
      return "an integer";
    case toml::node_type::floating_point:
      return "a float";
    case toml::node_type::boolean:
      return "a boolean";
    case toml::node_type::date:
      return "a date";
    case toml::node_type::time:
      return "a time";
    case toml::node_type::date_time:
      return "a date-time";
    case toml::node_type::array:
      return "an array";
    case toml::node_type::table:
      return "a table";
    default:
      return "nothing";
  }
}

// The value as written, for "KEY = VALUE is ..." (short; tables and arrays by kind).
std::string node_text(const toml::node& n) {
  if (auto v = n.as_integer()) return std::to_string(v->get());
  if (auto v = n.as_floating_point()) return format_double(v->get());
  if (auto v = n.as_boolean()) return v->get() ? "true" : "false";
  if (auto v = n.as_string()) return quote_text(v->get());
  if (n.is_array()) return "[...]";
  if (n.is_table()) return "{...}";
  std::ostringstream os;
  n.visit([&](const auto& x) {
    if constexpr (toml::is_date<decltype(x)> || toml::is_time<decltype(x)> ||
                  toml::is_date_time<decltype(x)>)
      os << x;
  });
  return os.str();
}

// ---------------------------------------------------------------------------------------
// "Did you mean" over the full dotted key list.

std::string normalized(std::string_view s) {
  std::string out;
  for (char c : s) {
    if (c == '_' || c == '-' || c == ' ') continue;
    out += static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  }
  return out;
}

// Edit distance with adjacent transpositions (optimal string alignment): "sampels" is one
// typo away from "samples".
std::size_t levenshtein(std::string_view a, std::string_view b) {
  const std::size_t w = b.size() + 1;
  std::vector<std::size_t> d((a.size() + 1) * w);
  for (std::size_t i = 0; i <= a.size(); ++i) d[i * w] = i;
  for (std::size_t j = 0; j <= b.size(); ++j) d[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const std::size_t cost = a[i - 1] == b[j - 1] ? 0 : 1;
      std::size_t v =
          std::min({d[(i - 1) * w + j] + 1, d[i * w + j - 1] + 1, d[(i - 1) * w + j - 1] + cost});
      if (i > 1 && j > 1 && a[i - 1] == b[j - 2] && a[i - 2] == b[j - 1])
        v = std::min(v, d[(i - 2) * w + j - 2] + 1);
      d[i * w + j] = v;
    }
  }
  return d.back();
}

std::string_view parent_of(std::string_view key) {
  const auto dot = key.rfind('.');
  return dot == std::string_view::npos ? std::string_view{} : key.substr(0, dot);
}

std::string_view leaf_of(std::string_view key) {
  return key.substr(key.rfind('.') + 1);
}

// Score of `cand` (a key or one of its aliases, as "parent.name") against the unknown key:
// lower is better. A matching leaf in another table costs 2 (N = 5 at top level -> system.N).
std::size_t match_score(std::string_view unknown, std::string_view cand) {
  const std::size_t full = levenshtein(normalized(unknown), normalized(cand));
  const std::size_t leaf = levenshtein(normalized(leaf_of(unknown)), normalized(leaf_of(cand))) +
                           (parent_of(unknown) == parent_of(cand) ? 0 : 2);
  std::size_t score = std::min(full, leaf);
  const std::string ul = normalized(leaf_of(unknown)), cl = normalized(leaf_of(cand));
  // A long enough fragment of the name ("area" for area_fraction) is a good hint too.
  if (ul.size() >= 3 && cl.find(ul) != std::string::npos)
    score = std::min<std::size_t>(score, parent_of(unknown) == parent_of(cand) ? 1 : 2);
  return score;
}

// " (did you mean X?)" or " (valid keys in [T]: ...)" / " (valid tables: ...)".
std::string suggestion(std::string_view unknown, bool want_table) {
  const KeySpec* best = nullptr;
  std::size_t best_score = std::numeric_limits<std::size_t>::max();
  if (unknown.size() <= 80) {  // longer is no typo; keeps the work bounded
    for (const auto& k : kKeys) {
      if (want_table && k.type != table) continue;
      auto consider = [&](std::string_view cand) {
        const std::size_t s = match_score(unknown, cand);
        if (s < best_score) best_score = s, best = &k;
      };
      consider(k.key);
      std::string_view rest = k.aliases;
      while (!rest.empty()) {
        const auto sp = rest.find(' ');
        const std::string_view alias = rest.substr(0, sp);
        std::string cand(parent_of(k.key));
        cand += (cand.empty() ? "" : ".") + std::string(alias);
        consider(cand);
        rest = sp == std::string_view::npos ? std::string_view{} : rest.substr(sp + 1);
      }
    }
  }
  const std::size_t leaf_len = normalized(leaf_of(unknown)).size();
  if (best && best_score <= std::max<std::size_t>(2, leaf_len / 3)) {
    if (best->type == table) return " (did you mean [" + std::string(best->key) + "]?)";
    return " (did you mean " + std::string(best->key) + "?)";
  }
  // Nothing close: list what the enclosing table allows.
  const std::string_view parent = parent_of(unknown);
  std::string list;
  for (const auto& k : kKeys) {
    if (parent_of(k.key) != parent || (parent.empty() && k.type != table)) continue;
    list += (list.empty() ? "" : ", ") + std::string(k.leaf());
  }
  if (list.empty()) return "";
  if (parent.empty()) return " (valid tables: " + list + ")";
  return " (valid keys in [" + std::string(parent) + "]: " + list + ")";
}

// ---------------------------------------------------------------------------------------
// Scene field access by key: the one place that maps keys to struct members.

using Value = std::variant<std::int64_t, double, bool, std::uint64_t, std::vector<std::string>>;

bool table_present(const Scene& s, std::string_view key) {
  if (key == "driving") return s.model.rotational || s.model.translational;
  if (key == "driving.rotational") return s.model.rotational.has_value();
  if (key == "driving.translational") return s.model.translational.has_value();
  if (key == "initial") return s.initial_given;
  return true;
}

void set_table_present(Scene& s, std::string_view key) {
  if (key == "driving.rotational" && !s.model.rotational) s.model.rotational.emplace();
  if (key == "driving.translational" && !s.model.translational) s.model.translational.emplace();
  if (key == "initial") s.initial_given = true;
}

// The driving table a driving.* key belongs to; nullptr when that table is absent.
template <class S>
auto driving_of(S& s, std::string_view key) -> decltype(&*s.model.rotational) {
  auto& d = key.starts_with("driving.rotational.")      ? s.model.rotational
            : key.starts_with("driving.translational.") ? s.model.translational
                                                        : s.model.rotational;
  if (!key.starts_with("driving.") || !d) return nullptr;
  return &*d;
}

std::vector<std::string> histogram_list(const ObserveParams& o) {
  std::vector<std::string> h;
  if (o.hist_omega) h.emplace_back("omega");
  if (o.hist_v) h.emplace_back("v");
  return h;
}

Value get_value(const Scene& s, std::string_view key) {
  const auto& m = s.model;
  if (key == "system.N") return std::int64_t{m.N};
  if (key == "system.area_fraction") return m.area_fraction;
  if (key == "system.q") return m.q;
  if (key == "collision.r") return m.r;
  if (key == "collision.r_t") return m.r_t;
  if (key == "collision.tc") return m.tc;
  if (key.starts_with("driving.")) {
    const engine::Driving* d = driving_of(s, key);
    const engine::Driving def{};
    if (!d) d = &def;  // only reached for the reference table's defaults
    return leaf_of(key) == "f_dr" ? d->f_dr : d->T_dr;
  }
  if (key == "initial.T_tr") return m.T_tr0;
  if (key == "initial.T_rot") return m.T_rot0;
  if (key == "run.replicas") return std::int64_t{s.run.replicas};
  if (key == "run.seed") return s.run.seed;
  if (key == "run.equilibrate") return s.run.equilibrate;
  if (key == "run.sample") return s.run.sample;
  if (key == "run.samples") return std::int64_t{s.run.samples};
  if (key == "observe.histograms") return histogram_list(s.observe);
  if (key == "observe.bins") return std::int64_t{s.observe.bins};
  if (key == "observe.range") return s.observe.range;
  if (key == "observe.snapshot") return s.observe.snapshot;
  if (key == "observe.bootstrap") return std::int64_t{s.observe.bootstrap};
  return false;  // tables have no value
}

void set_value(Scene& s, std::string_view key, const Value& v) {
  auto& m = s.model;
  auto i = [&] { return static_cast<int>(std::get<std::int64_t>(v)); };
  auto d = [&] { return std::get<double>(v); };
  if (key == "system.N")
    m.N = i();
  else if (key == "system.area_fraction")
    m.area_fraction = d();
  else if (key == "system.q")
    m.q = d();
  else if (key == "collision.r")
    m.r = d();
  else if (key == "collision.r_t")
    m.r_t = d();
  else if (key == "collision.tc")
    m.tc = d();
  else if (engine::Driving* dr = driving_of(s, key))
    (leaf_of(key) == "f_dr" ? dr->f_dr : dr->T_dr) = d();
  else if (key == "initial.T_tr")
    m.T_tr0 = d();
  else if (key == "initial.T_rot")
    m.T_rot0 = d();
  else if (key == "run.replicas")
    s.run.replicas = i();
  else if (key == "run.seed")
    s.run.seed = std::get<std::uint64_t>(v);
  else if (key == "run.equilibrate")
    s.run.equilibrate = d();
  else if (key == "run.sample")
    s.run.sample = d();
  else if (key == "run.samples")
    s.run.samples = i();
  else if (key == "observe.histograms") {
    const auto& h = std::get<std::vector<std::string>>(v);
    s.observe.hist_omega = std::find(h.begin(), h.end(), "omega") != h.end();
    s.observe.hist_v = std::find(h.begin(), h.end(), "v") != h.end();
  } else if (key == "observe.bins")
    s.observe.bins = i();
  else if (key == "observe.range")
    s.observe.range = d();
  else if (key == "observe.snapshot")
    s.observe.snapshot = std::get<bool>(v);
  else if (key == "observe.bootstrap")
    s.observe.bootstrap = i();
}

// ---------------------------------------------------------------------------------------
// Validation of a parsed table.

struct Context {
  std::string source;  // file name or "scene", for locations
  bool is_file = false;
  std::vector<std::string> override_texts;  // "--set" text per overridden key
  std::vector<std::string> override_keys;
};

// " (at FILE:LINE)" or " (from --set K=V)": where the offending value came from.
std::string where(const Context& ctx, std::string_view key, const toml::node* n) {
  // The last override touching this key (or a table above it) is the one that counts.
  for (std::size_t i = ctx.override_keys.size(); i-- > 0;) {
    const std::string& ok = ctx.override_keys[i];
    if (key == ok || (key.starts_with(ok) && key.size() > ok.size() && key[ok.size()] == '.'))
      return " (from --set " + ctx.override_texts[i] + ")";
  }
  if (n && n->source().begin.line > 0)
    return " (at " + ctx.source + ":" + std::to_string(n->source().begin.line) + ")";
  return "";
}

[[noreturn]] void fail_range(const Context& ctx, const KeySpec& k, const toml::node& n) {
  // The hidden sanity bound is shown only to a value that is above it.
  const double x = n.is_integer()          ? static_cast<double>(n.as_integer()->get())
                   : n.is_floating_point() ? n.as_floating_point()->get()
                                           : k.max;
  const bool full = !(x <= k.max);
  throw InputError(std::string(k.key) + " = " + node_text(n) + " is out of range: allowed " +
                   range_text(k, full) + where(ctx, k.key, &n));
}

[[noreturn]] void fail_type(const Context& ctx, const KeySpec& k, const toml::node& n) {
  throw InputError(std::string(k.key) + " = " + node_text(n) + " has the wrong type: expected " +
                   expectation(k) + ", got " + node_type_name(n) + where(ctx, k.key, &n));
}

bool in_range(const KeySpec& k, double x) {
  if (!(x == x)) return false;  // NaN
  if (k.min_open ? !(x > k.min) : !(x >= k.min)) return false;
  if (k.max_open ? !(x < k.max) : !(x <= k.max)) return false;
  return true;
}

Value convert_real(const Context& ctx, const KeySpec& k, const toml::node& n) {
  double x;
  if (auto iv = n.as_integer())
    x = static_cast<double>(iv->get());
  else if (auto fv = n.as_floating_point())
    x = fv->get();
  else
    fail_type(ctx, k, n);
  if (k.key == "system.area_fraction" && x >= engine::kClosePacking) {
    throw InputError("system.area_fraction = " + node_text(n) +
                     " is at/above close packing π/(2√3) ≈ 0.9069: no packing of disks is "
                     "that dense (allowed " +
                     range_text(k) + ")" + where(ctx, k.key, &n));
  }
  if (k.key == "system.area_fraction" && x > k.max) {
    throw InputError(
        "system.area_fraction = " + node_text(n) +
        " cannot be prepared: the lattice start supports area_fraction <= " + format_double(k.max) +
        " (allowed " + range_text(k) + ")" + where(ctx, k.key, &n));
  }
  if (!in_range(k, x)) fail_range(ctx, k, n);
  return x;
}

// Integers; an integer-valued float (N = 1e4) is accepted, N = 1.5 is not.
Value convert_integer(const Context& ctx, const KeySpec& k, const toml::node& n) {
  if (auto iv = n.as_integer()) {
    const std::int64_t v = iv->get();
    if (!in_range(k, static_cast<double>(v))) fail_range(ctx, k, n);
    return v;
  }
  if (auto fv = n.as_floating_point()) {
    const double x = fv->get();
    if (!std::isfinite(x) || x != std::floor(x)) fail_type(ctx, k, n);
    if (!in_range(k, x)) {
      throw InputError(std::string(k.key) + " = " + node_text(n) +
                       " is out of range: expected an integer " + range_text(k, true) +
                       where(ctx, k.key, &n));
    }
    return static_cast<std::int64_t>(x);
  }
  fail_type(ctx, k, n);
}

Value convert_seed(const Context& ctx, const KeySpec& k, const toml::node& n) {
  if (auto iv = n.as_integer()) {
    if (iv->get() < 0) fail_range(ctx, k, n);
    return static_cast<std::uint64_t>(iv->get());
  }
  if (auto fv = n.as_floating_point()) {
    const double x = fv->get();
    if (!std::isfinite(x) || x != std::floor(x)) fail_type(ctx, k, n);
    // Beyond 2^53 a float no longer names one integer.
    if (x < 0 || x > 9007199254740992.0) fail_range(ctx, k, n);
    return static_cast<std::uint64_t>(x);
  }
  if (auto sv = n.as_string()) {
    const std::string& s = sv->get();
    std::uint64_t v = 0;
    const auto res = std::from_chars(s.data(), s.data() + s.size(), v);
    if (s.empty() || res.ec != std::errc{} || res.ptr != s.data() + s.size()) {
      throw InputError(std::string(k.key) + " = " + quote_text(s) +
                       " is not a seed: expected an integer 0 <= seed <= 18446744073709551615" +
                       where(ctx, k.key, &n));
    }
    return v;
  }
  fail_type(ctx, k, n);
}

Value convert_histograms(const Context& ctx, const KeySpec& k, const toml::node& n) {
  std::vector<std::string> names;
  if (auto sv = n.as_string()) {
    // One string "omega,v" (from --set observe.histograms=omega,v).
    for (const auto& item : split_value_list(sv->get()))
      if (!item.empty()) names.push_back(item);
  } else if (auto arr = n.as_array()) {
    for (const auto& el : *arr) {
      auto s = el.as_string();
      if (!s) {
        throw InputError("observe.histograms: element " + node_text(el) +
                         " has the wrong type: expected a string, \"omega\" or \"v\"" +
                         where(ctx, k.key, &n));
      }
      names.push_back(s->get());
    }
  } else {
    fail_type(ctx, k, n);
  }
  for (const auto& name : names) {
    if (std::find(kHistogramNames.begin(), kHistogramNames.end(), name) == kHistogramNames.end()) {
      std::string hint;
      if (name.size() <= 80) {
        for (auto h : kHistogramNames)
          if (levenshtein(normalized(name), h) <= 2 || normalized(name).starts_with(h))
            hint = " (did you mean \"" + std::string(h) + "\"?)";
      }
      throw InputError("observe.histograms: unknown histogram " + quote_text(name) +
                       ": allowed \"omega\", \"v\"" + hint + where(ctx, k.key, &n));
    }
  }
  return names;
}

Value convert(const Context& ctx, const KeySpec& k, const toml::node& n) {
  switch (k.type) {
    case real:
      return convert_real(ctx, k, n);
    case integer:
      return convert_integer(ctx, k, n);
    case seed:
      return convert_seed(ctx, k, n);
    case boolean:
      if (auto b = n.as_boolean()) return b->get();
      fail_type(ctx, k, n);
    case histograms:
      return convert_histograms(ctx, k, n);
    case table:
      break;
  }
  return false;
}

// Walks what the file contains: anything not in the key table is an error.
void check_known(const Context& ctx, const toml::table& tbl, const std::string& prefix) {
  for (auto&& [key, node] : tbl) {
    const std::string full =
        prefix.empty() ? std::string(key.str()) : prefix + "." + std::string(key.str());
    const KeySpec* spec = find_scene_key(full);
    if (!spec) {
      const bool is_table = node.is_table() || node.is_array_of_tables();
      throw InputError("unknown " + std::string(is_table ? "table [" : "key ") +
                       std::string(InputError::one_line(full).substr(0, 80)) +
                       (is_table ? "]" : "") + suggestion(full, is_table) +
                       where(ctx, full, &node));
    }
    if (spec->type == table) {
      if (!node.is_table()) {
        throw InputError(full + " must be a table ([" + full + "]), got " + node_type_name(node) +
                         where(ctx, full, &node));
      }
      check_known(ctx, *node.as_table(), full);
    }
  }
}

const toml::node* lookup(const toml::table& root, std::string_view dotted) {
  const toml::table* tbl = &root;
  while (true) {
    const auto dot = dotted.find('.');
    const toml::node* n = tbl->get(dotted.substr(0, dot));
    if (!n || dot == std::string_view::npos) return n;
    tbl = n->as_table();
    if (!tbl) return nullptr;
    dotted = dotted.substr(dot + 1);
  }
}

Scene build_scene(const Context& ctx, const toml::table& root) {
  check_known(ctx, root, "");
  Scene s;
  for (const auto& k : kKeys) {
    const toml::node* n = lookup(root, k.key);
    if (k.type == table) {
      if (n) set_table_present(s, k.key);
      continue;
    }
    if (!n) {
      if (k.required)
        throw InputError("missing required key " + std::string(k.key) + " (" + expectation(k) +
                         ")" + (ctx.is_file ? " in " + ctx.source : ""));
      continue;
    }
    set_value(s, k.key, convert(ctx, k, *n));
  }
  return s;
}

// ---------------------------------------------------------------------------------------
// The resolved scene as JSON (scene_to_json's output) -> the same TOML tree the parser sees.

constexpr std::string_view kJsonSource = "resolved scene (JSON)";

std::string json_type_name(const nlohmann::json& j) {
  switch (j.type()) {
    case nlohmann::json::value_t::null:
      return "null";
    case nlohmann::json::value_t::boolean:
      return "a boolean";
    case nlohmann::json::value_t::number_integer:
    case nlohmann::json::value_t::number_unsigned:
      return "an integer";
    case nlohmann::json::value_t::number_float:
      return "a float";
    case nlohmann::json::value_t::string:
      return "a string";
    case nlohmann::json::value_t::array:
      return "an array";
    case nlohmann::json::value_t::object:
      return "an object";
    default:
      return "a binary value";
  }
}

[[noreturn]] void fail_json_type(const std::string& key, const nlohmann::json& j,
                                 std::string expected = "") {
  if (const KeySpec* spec = find_scene_key(key); spec && expected.empty())
    expected = expectation(*spec);
  throw InputError(std::string(kJsonSource) + ": " + InputError::one_line(key).substr(0, 80) +
                   " has the wrong type: expected " + (expected.empty() ? "a value" : expected) +
                   ", got " + json_type_name(j));
}

// A JSON value as a TOML node; `key` is the dotted key, for messages.
toml::table json_object_to_toml(const nlohmann::json& obj, const std::string& prefix);

void insert_json(toml::table& tbl, const std::string& leaf, const nlohmann::json& j,
                 const std::string& key) {
  using T = nlohmann::json::value_t;
  switch (j.type()) {
    case T::object:
      tbl.insert_or_assign(leaf, json_object_to_toml(j, key));
      return;
    case T::boolean:
      tbl.insert_or_assign(leaf, j.get<bool>());
      return;
    case T::number_integer:
      tbl.insert_or_assign(leaf, j.get<std::int64_t>());
      return;
    case T::number_unsigned: {
      const auto u = j.get<std::uint64_t>();
      // TOML integers are int64: a larger seed is the decimal string run.seed also accepts.
      if (u > static_cast<std::uint64_t>(std::numeric_limits<std::int64_t>::max()))
        tbl.insert_or_assign(leaf, std::to_string(u));
      else
        tbl.insert_or_assign(leaf, static_cast<std::int64_t>(u));
      return;
    }
    case T::number_float:
      tbl.insert_or_assign(leaf, j.get<double>());
      return;
    case T::string:
      tbl.insert_or_assign(leaf, j.get<std::string>());
      return;
    case T::array: {
      toml::array arr;
      for (const auto& el : j) {
        if (el.is_string())
          arr.push_back(el.get<std::string>());
        else if (el.is_number_integer())
          arr.push_back(el.get<std::int64_t>());
        else if (el.is_number())
          arr.push_back(el.get<double>());
        else if (el.is_boolean())
          arr.push_back(el.get<bool>());
        else
          fail_json_type(key, j);
      }
      tbl.insert_or_assign(leaf, std::move(arr));
      return;
    }
    default:
      fail_json_type(key, j);
  }
}

toml::table json_object_to_toml(const nlohmann::json& obj, const std::string& prefix) {
  toml::table tbl;
  for (const auto& [leaf, value] : obj.items()) {
    const std::string key = prefix.empty() ? leaf : prefix + "." + leaf;
    if (key == "name" || key == "source" || key == "observe.skipped_histograms") continue;
    insert_json(tbl, leaf, value, key);
  }
  return tbl;
}

// ---------------------------------------------------------------------------------------
// Lexical pre-check. toml++ 3.3 reaches __builtin_unreachable() (undefined behaviour) when it
// asks whether some non-ASCII characters are whitespace (marzer/tomlplusplus #190, #295).
// It asks outside strings, inside quoted keys, after backslashes in """ strings and more,
// all found by app/fuzz_scene.cpp. No scene value needs non-ASCII text, so a scene is ASCII
// outside comments (which toml++ reads safely) and is checked for that before toml++ sees
// it. The scanner only has to find comments: it follows strings so '#' in "..." is no
// comment.

[[noreturn]] void fail_lexical(const std::string& source, std::size_t line, std::size_t col,
                               const std::string& what) {
  throw InputError(source + ":" + std::to_string(line) + ":" + std::to_string(col) +
                   ": TOML syntax error: " + what);
}

// Length of the UTF-8 sequence at s[i] (1 for ASCII), 0 if it is not valid UTF-8.
std::size_t utf8_length(std::string_view s, std::size_t i, char32_t& cp) {
  const auto b = [&](std::size_t k) { return static_cast<unsigned char>(s[i + k]); };
  const unsigned char c = b(0);
  const std::size_t n = c < 0x80           ? 1
                        : (c >> 5) == 0x6  ? 2
                        : (c >> 4) == 0xe  ? 3
                        : (c >> 3) == 0x1e ? 4
                                           : 0;
  if (n == 0 || i + n > s.size()) return 0;
  cp = n == 1 ? c : n == 2 ? (c & 0x1f) : n == 3 ? (c & 0x0f) : (c & 0x07);
  for (std::size_t k = 1; k < n; ++k) {
    if ((b(k) & 0xc0) != 0x80) return 0;
    cp = (cp << 6) | (b(k) & 0x3f);
  }
  constexpr char32_t kMin[] = {0, 0, 0x80, 0x800, 0x10000};
  if (cp < kMin[n] || cp > 0x10ffff || (cp >= 0xd800 && cp <= 0xdfff)) return 0;
  return n;
}

std::string codepoint_text(char32_t cp) {
  constexpr char kHex[] = "0123456789ABCDEF";
  std::string h;
  for (int shift = 20; shift >= 0; shift -= 4)
    if ((cp >> shift) != 0 || shift < 16) h += kHex[(cp >> shift) & 0xf];
  return "U+" + h;
}

void guard_toml(std::string_view s, const std::string& source) {
  enum class State { normal, comment, basic, literal, ml_basic, ml_literal };
  State state = State::normal;
  std::size_t line = 1, col = 1;
  auto run_of = [&](std::size_t i, char q) {
    std::size_t n = 0;
    while (i + n < s.size() && s[i + n] == q) ++n;
    return n;
  };
  for (std::size_t i = 0; i < s.size();) {
    char32_t cp = 0;
    const std::size_t len = utf8_length(s, i, cp);
    if (len == 0) fail_lexical(source, line, col, "not valid UTF-8 (a scene file is UTF-8 text)");
    if (len > 1 && state != State::comment) {
      fail_lexical(source, line, col,
                   "non-ASCII character " + codepoint_text(cp) +
                       " outside a comment (scenes are ASCII apart from comments)");
    }
    const char c = s[i];
    std::size_t step = len;
    if (c == '\n') {
      if (state != State::ml_basic && state != State::ml_literal) state = State::normal;
      ++line;
      col = 1;
      ++i;
      continue;
    }
    switch (state) {
      case State::normal:
        if (c == '#') {
          state = State::comment;
        } else if (c == '"' || c == '\'') {
          const bool ml = run_of(i, c) >= 3;
          state = c == '"' ? (ml ? State::ml_basic : State::basic)
                           : (ml ? State::ml_literal : State::literal);
          step = ml ? 3 : 1;
        }
        break;
      case State::comment:
        break;
      case State::basic:
      case State::ml_basic:
        if (c == '\\' && i + 1 < s.size() && s[i + 1] != '\n' &&
            static_cast<unsigned char>(s[i + 1]) < 0x80) {
          step = 2;  // an escaped quote does not end the string (non-ASCII is refused above)
        } else if (c == '"' && state == State::basic) {
          state = State::normal;
        } else if (c == '"' && run_of(i, '"') >= 3) {
          step = std::min<std::size_t>(run_of(i, '"'), 5);  // """" ends with a quote inside
          state = State::normal;
        }
        break;
      case State::literal:
        if (c == '\'') state = State::normal;
        break;
      case State::ml_literal:
        if (c == '\'' && run_of(i, '\'') >= 3) {
          step = std::min<std::size_t>(run_of(i, '\''), 5);
          state = State::normal;
        }
        break;
    }
    i += step;
    col += step;
  }
}

// Invalid UTF-8 (a file name is just bytes) replaced by U+FFFD, so JSON writers do not throw.
std::string utf8_or_replacement(std::string_view s) {
  std::string out;
  for (std::size_t i = 0; i < s.size();) {
    char32_t cp = 0;
    const std::size_t n = utf8_length(s, i, cp);
    if (n == 0) {
      out += "\xEF\xBF\xBD";
      ++i;
    } else {
      out += s.substr(i, n);
      i += n;
    }
  }
  return out;
}

toml::table parse_toml(std::string_view text, const std::string& source) {
  guard_toml(text, source);
  try {
    return toml::parse(text, source);
  } catch (const toml::parse_error& e) {
    const auto& b = e.source().begin;
    throw InputError(source + ":" + std::to_string(b.line) + ":" + std::to_string(b.column) +
                     ": TOML syntax error: " + std::string(e.description()));
  }
}

// ---------------------------------------------------------------------------------------
// --set KEY=VALUE

// VALUE as a TOML value; anything that is not one (a bare word) is a string.
toml::table parse_override_value(std::string_view value) {
  try {
    toml::table doc = parse_toml("v = " + std::string(value), "--set");
    if (doc.size() == 1 && doc.get("v")) return doc;
  } catch (const InputError&) {
  }
  toml::table doc;
  doc.insert_or_assign("v", std::string(value));
  return doc;
}

std::string trim(std::string_view s) {
  const auto b = s.find_first_not_of(" \t");
  if (b == std::string_view::npos) return "";
  const auto e = s.find_last_not_of(" \t");
  return std::string(s.substr(b, e - b + 1));
}

void apply_override(toml::table& root, const std::string& text, Context& ctx) {
  const auto eq = text.find('=');
  const std::string key = eq == std::string::npos ? trim(text) : trim(text.substr(0, eq));
  if (eq == std::string::npos || key.empty()) {
    throw InputError("--set " + quote_text(text) +
                     ": expected KEY=VALUE with a dotted scene key, e.g. --set collision.r=0.1");
  }
  const KeySpec* spec = find_scene_key(key);
  if (!spec) {
    throw InputError("--set " + InputError::one_line(text).substr(0, 100) + ": unknown key " +
                     InputError::one_line(key).substr(0, 80) + suggestion(key, false));
  }
  toml::table value_doc = parse_override_value(trim(text.substr(eq + 1)));
  toml::node& value = *value_doc.get("v");

  // Walk (and create) the tables above the key.
  toml::table* tbl = &root;
  std::string_view rest = spec->key;
  std::string walked;
  for (auto dot = rest.find('.'); dot != std::string_view::npos; dot = rest.find('.')) {
    const std::string seg(rest.substr(0, dot));
    walked += (walked.empty() ? "" : ".") + seg;
    toml::node* n = tbl->get(seg);
    if (!n) n = tbl->insert_or_assign(seg, toml::table{}).first->second.as_table();
    if (!n->is_table()) {
      throw InputError("--set " + text + ": cannot set " + key + " because " + walked +
                       " is not a table in the scene");
    }
    tbl = n->as_table();
    rest = rest.substr(dot + 1);
  }
  const std::string leaf(rest);

  if (spec->type == table) {
    // true: present with defaults; false: absent (not simulated); {..}: replaced.
    if (auto b = value.as_boolean()) {
      if (b->get()) {
        if (!tbl->get(leaf)) tbl->insert_or_assign(leaf, toml::table{});
      } else {
        if (spec->required)
          throw InputError("--set " + text + ": [" + key + "] is required and cannot be removed");
        tbl->erase(leaf);
      }
    } else if (auto t = value.as_table()) {
      tbl->insert_or_assign(leaf, std::move(*t));
    } else {
      throw InputError("--set " + text + ": [" + key +
                       "] is a table: give true (present with defaults), false (absent) or an "
                       "inline table such as {f_dr = 50.0}");
    }
  } else {
    value.visit([&](auto&& v) { tbl->insert_or_assign(leaf, std::move(v)); });
  }
  ctx.override_keys.push_back(key);
  ctx.override_texts.push_back(InputError::one_line(text).substr(0, 100));
}

Scene parse_impl(std::string_view text, const std::vector<std::string>& overrides,
                 const std::string& source, bool is_file) {
  toml::table root = parse_toml(text, source);
  Context ctx{source, is_file, {}, {}};
  for (const auto& o : overrides) apply_override(root, o, ctx);
  return build_scene(ctx, root);
}

// ---------------------------------------------------------------------------------------
// Writers

std::string toml_value(const Value& v) {
  return std::visit(
      [](const auto& x) -> std::string {
        using T = std::decay_t<decltype(x)>;
        if constexpr (std::is_same_v<T, std::int64_t>)
          return std::to_string(x);
        else if constexpr (std::is_same_v<T, double>)
          return toml_double(x);
        else if constexpr (std::is_same_v<T, bool>)
          return x ? "true" : "false";
        else if constexpr (std::is_same_v<T, std::uint64_t>) {
          // TOML integers are int64: larger seeds are written as a decimal string.
          if (x > static_cast<std::uint64_t>(std::numeric_limits<std::int64_t>::max()))
            return "\"" + std::to_string(x) + "\"";
          return std::to_string(x);
        } else {
          std::string s = "[";
          for (std::size_t i = 0; i < x.size(); ++i) s += (i ? ", \"" : "\"") + x[i] + "\"";
          return s + "]";
        }
      },
      v);
}

nlohmann::json json_value(const Value& v) {
  return std::visit([](const auto& x) { return nlohmann::json(x); }, v);
}

}  // namespace

// -----------------------------------------------------------------------------------------

std::span<const KeySpec> scene_keys() {
  return kKeys;
}

const KeySpec* find_scene_key(std::string_view dotted) {
  for (const auto& k : kKeys)
    if (k.key == dotted) return &k;
  return nullptr;
}

Scene parse_scene_string(std::string_view toml, const std::vector<std::string>& overrides,
                         std::string name) {
  Scene s = parse_impl(toml, overrides, name, false);
  s.name = std::move(name);
  return s;
}

Scene parse_scene_file(const std::string& path, const std::vector<std::string>& overrides) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec))
    throw InputError("cannot read scene file " + path + ": it is a directory");
  errno = 0;
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    const int err = errno;
    throw InputError("cannot read scene file " + path + ": " +
                     (err ? std::error_code(err, std::generic_category()).message()
                          : std::string("cannot open it")));
  }
  std::string text(kMaxFileBytes + 1, '\0');
  in.read(text.data(), static_cast<std::streamsize>(text.size()));
  if (in.bad()) throw InputError("cannot read scene file " + path + ": read error");
  text.resize(static_cast<std::size_t>(in.gcount()));
  if (text.size() > kMaxFileBytes)
    throw InputError("cannot read scene file " + path + ": larger than 16 MiB, not a scene");
  Scene s = parse_impl(text, overrides, path, true);
  s.name = std::filesystem::path(path).stem().string();
  s.source_path = path;
  return s;
}

Scene scene_from_json(const nlohmann::json& resolved) {
  if (!resolved.is_object()) {
    throw InputError(std::string(kJsonSource) + ": expected a JSON object, got " +
                     json_type_name(resolved));
  }
  const Context ctx{std::string(kJsonSource), false, {}, {}};
  Scene s = build_scene(ctx, json_object_to_toml(resolved, ""));
  auto text = [&](const char* key) -> std::string {
    const auto it = resolved.find(key);
    if (it == resolved.end()) return "";
    if (!it->is_string()) fail_json_type(key, *it, "a string");
    return it->get<std::string>();
  };
  s.name = text("name");
  s.source_path = text("source");
  return s;
}

nlohmann::json scene_to_json(const Scene& scene) {
  nlohmann::json j = nlohmann::json::object();
  if (!scene.name.empty()) j["name"] = utf8_or_replacement(scene.name);
  if (!scene.source_path.empty()) j["source"] = utf8_or_replacement(scene.source_path);
  for (const auto& k : kKeys) {
    if (!table_present(scene, k.type == table ? k.key : parent_of(k.key))) continue;
    if (k.type == table) continue;
    nlohmann::json::json_pointer ptr;
    std::string_view rest = k.key;
    for (auto dot = rest.find('.');; dot = rest.find('.')) {
      ptr /= std::string(rest.substr(0, dot));
      if (dot == std::string_view::npos) break;
      rest = rest.substr(dot + 1);
    }
    j[ptr] = json_value(get_value(scene, k.key));
  }
  if (scene.observe.hist_omega && !scene.model.has_rotation())
    j["observe"]["skipped_histograms"] = {"omega"};
  return j;
}

std::string scene_to_toml(const Scene& scene) {
  std::string out = "# roughgas scene";
  if (!scene.name.empty()) {
    // Printable ASCII only, so the file passes guard_toml whatever the name is.
    std::string name = scene.name.substr(0, 80);
    for (char& c : name)
      if (c < 0x20 || c > 0x7e) c = '?';
    out += " \"" + name + "\"";
  }
  out += ", resolved: every key with its value in force\n";
  for (const auto& k : kKeys) {
    if (k.type == table) {
      if (k.key == "driving" || !table_present(scene, k.key)) continue;
      out += "\n[" + std::string(k.key) + "]\n";
      continue;
    }
    if (!table_present(scene, parent_of(k.key))) continue;
    std::string line = std::string(k.leaf()) + " = " + toml_value(get_value(scene, k.key));
    line.resize(std::max<std::size_t>(line.size() + 1, 28), ' ');
    out += line + "# " + std::string(k.meaning.substr(0, k.meaning.find(';'))) + "\n";
  }
  return out;
}

std::string scene_reference_markdown() {
  const Scene pristine;
  Scene def;  // defaults come from the struct, with the optional tables engaged
  def.model.rotational.emplace();
  def.model.translational.emplace();
  std::string md =
      "| key | type | default | allowed | meaning |\n"
      "|---|---|---|---|---|\n";
  for (const auto& k : kKeys) {
    if (k.type == table) {
      const char* presence = k.required                        ? "required"
                             : !table_present(pristine, k.key) ? "absent"
                                                               : "—";
      md += "| `[" + std::string(k.key) + "]` | table | " + presence + " | | " +
            std::string(k.meaning) + " |\n";
      continue;
    }
    std::string def_text = k.required ? "required" : toml_value(get_value(def, k.key));
    std::string allowed;
    switch (k.type) {
      case integer:
      case real:
      case seed:
        allowed = range_text(k);
        break;
      case boolean:
        allowed = "true, false";
        break;
      case histograms:
        allowed = "any of \"omega\", \"v\"";
        break;
      case table:
        break;
    }
    const char* type = k.type == real         ? "float"
                       : k.type == boolean    ? "bool"
                       : k.type == histograms ? "array of strings"
                       : k.type == seed       ? "integer or string"
                                              : "integer";
    md += "| `" + std::string(k.key) + "` | " + type + " | `" + def_text + "` | " + allowed +
          " | " + std::string(k.meaning) + " |\n";
  }
  return md;
}

bool same_scene(const Scene& a, const Scene& b) {
  auto same_drive = [](const std::optional<engine::Driving>& x,
                       const std::optional<engine::Driving>& y) {
    if (x.has_value() != y.has_value()) return false;
    return !x || (x->f_dr == y->f_dr && x->T_dr == y->T_dr);
  };
  const auto &m = a.model, &n = b.model;
  return m.N == n.N && m.area_fraction == n.area_fraction && m.q == n.q && m.r == n.r &&
         m.r_t == n.r_t && m.tc == n.tc && same_drive(m.rotational, n.rotational) &&
         same_drive(m.translational, n.translational) && m.T_tr0 == n.T_tr0 &&
         m.T_rot0 == n.T_rot0 && a.initial_given == b.initial_given &&
         a.run.replicas == b.run.replicas && a.run.seed == b.run.seed &&
         a.run.equilibrate == b.run.equilibrate && a.run.sample == b.run.sample &&
         a.run.samples == b.run.samples && a.observe.hist_omega == b.observe.hist_omega &&
         a.observe.hist_v == b.observe.hist_v && a.observe.bins == b.observe.bins &&
         a.observe.range == b.observe.range && a.observe.snapshot == b.observe.snapshot &&
         a.observe.bootstrap == b.observe.bootstrap;
}

std::vector<std::string> split_value_list(std::string_view list) {
  std::vector<std::string> items;
  std::string cur;
  int depth = 0;
  char quote = 0;
  for (char c : list) {
    if (quote) {
      if (c == quote) quote = 0;
    } else if (c == '"' || c == '\'') {
      quote = c;
    } else if (c == '[' || c == '{') {
      ++depth;
    } else if ((c == ']' || c == '}') && depth > 0) {
      --depth;
    } else if (c == ',' && depth == 0) {
      items.push_back(trim(cur));
      cur.clear();
      continue;
    }
    cur += c;
  }
  items.push_back(trim(cur));
  return items;
}

}  // namespace roughgas::app
