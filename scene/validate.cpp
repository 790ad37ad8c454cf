#include "scene/validate.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <numbers>
#include <sstream>
#include <system_error>

#include "engine/cell_grid.hpp"
#include "engine/lattice.hpp"
#include "scene/describe.hpp"
#include "scene/input_error.hpp"
#include "scene/parse.hpp"

namespace roughgas::scene_detail {
namespace {

using enum KeyType;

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

KeyValue convert_real(const Context& ctx, const KeySpec& k, const toml::node& n) {
  double x;
  if (auto iv = n.as_integer())
    x = static_cast<double>(iv->get());
  else if (auto fv = n.as_floating_point())
    x = fv->get();
  else
    fail_type(ctx, k, n);
  if (k.packing_limits && x >= engine::kClosePacking) {
    throw InputError(std::string(k.key) + " = " + node_text(n) +
                     " is at/above close packing π/(2√3) ≈ 0.9069: no packing of disks is "
                     "that dense (allowed " +
                     range_text(k) + ")" + where(ctx, k.key, &n));
  }
  if (k.packing_limits && x > k.max) {
    throw InputError(std::string(k.key) + " = " + node_text(n) +
                     " cannot be prepared: the lattice start supports " + std::string(k.leaf()) +
                     " <= " + format_double(k.max) + " (allowed " + range_text(k) + ")" +
                     where(ctx, k.key, &n));
  }
  if (!in_range(k, x)) fail_range(ctx, k, n);
  return x;
}

// Integers; an integer-valued float (N = 1e4) is accepted, N = 1.5 is not.
KeyValue convert_integer(const Context& ctx, const KeySpec& k, const toml::node& n) {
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

KeyValue convert_seed(const Context& ctx, const KeySpec& k, const toml::node& n) {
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

KeyValue convert_histograms(const Context& ctx, const KeySpec& k, const toml::node& n) {
  std::vector<std::string> names;
  if (auto sv = n.as_string()) {
    // One string "omega,v" (from --set observe.histograms=omega,v).
    for (const auto& item : split_value_list(sv->get()))
      if (!item.empty()) names.push_back(item);
  } else if (auto arr = n.as_array()) {
    for (const auto& el : *arr) {
      auto s = el.as_string();
      if (!s) {
        throw InputError(std::string(k.key) + ": element " + node_text(el) +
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
      throw InputError(std::string(k.key) + ": unknown histogram " + quote_text(name) +
                       ": allowed \"omega\", \"v\"" + hint + where(ctx, k.key, &n));
    }
  }
  return names;
}

KeyValue convert_choice(const Context& ctx, const KeySpec& k, const toml::node& n) {
  const auto sv = n.as_string();
  if (!sv) fail_type(ctx, k, n);
  const std::string& name = sv->get();
  if (std::find(k.choices.begin(), k.choices.end(), name) != k.choices.end()) return name;
  std::string allowed, hint;
  for (auto c : k.choices) {
    allowed += (allowed.empty() ? "\"" : ", \"") + std::string(c) + "\"";
    if (hint.empty() && name.size() <= 80 && levenshtein(normalized(name), normalized(c)) <= 2)
      hint = " (did you mean \"" + std::string(c) + "\"?)";
  }
  throw InputError(std::string(k.key) + " = " + quote_text(name) + " is not allowed: allowed " +
                   allowed + hint + where(ctx, k.key, &n));
}

KeyValue convert_targets(const Context& ctx, const KeySpec& k, const toml::node& n) {
  std::vector<std::string> items;
  if (auto sv = n.as_string()) {
    // One string "alpha_omega=0.06,R=1%" (from --set run.target=...).
    for (const auto& item : split_value_list(sv->get()))
      if (!item.empty()) items.push_back(item);
  } else if (auto arr = n.as_array()) {
    for (const auto& el : *arr) {
      auto s = el.as_string();
      if (!s) {
        throw InputError(std::string(k.key) + ": element " + node_text(el) +
                         " has the wrong type: expected a string KEY=ERROR" +
                         where(ctx, k.key, &n));
      }
      items.push_back(s->get());
    }
  } else {
    fail_type(ctx, k, n);
  }
  std::vector<std::string> canonical;
  for (const auto& item : items) {
    Target t;
    if (const auto why = parse_target(item, t); !why.empty())
      throw InputError(std::string(k.key) + ": " + quote_text(item.substr(0, 80)) + ": " + why +
                       where(ctx, k.key, &n));
    canonical.push_back(target_text(t));
  }
  return canonical;
}

KeyValue convert(const Context& ctx, const KeySpec& k, const toml::node& n) {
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
    case choice:
      return convert_choice(ctx, k, n);
    case targets:
      return convert_targets(ctx, k, n);
    case path:
      if (auto t = n.as_string()) {
        const std::string& v = t->get();
        if (v.size() > 4096 || v.find('\0') != std::string::npos)
          throw InputError(std::string(k.key) +
                           ": the path is longer than 4096 bytes or holds NUL" +
                           where(ctx, k.key, &n));
        return v;
      }
      fail_type(ctx, k, n);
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

}  // namespace

constexpr double kMsdMinSample = 128;
constexpr int kMinSpheres = 64;

// What does not work in 3D yet is refused, never silently computed with 2D formulas: the
// structure observables but g(r), trajectories and the particle files. observe.snapshot (the 2D
// snapshot figure) defaults to off in 3D and is refused when asked for.
static void refuse_not_in_3d(const Context& ctx, const toml::table& root, Scene& s) {
  auto refuse = [&](std::string_view key) {
    throw InputError(std::string(key) + " is not available in 3D yet (system.dimension = 3)" +
                     where(ctx, key, lookup(root, key)));
  };
  // observe.structure gives g(r) in 3D (S(k), number fluctuations, clusters stay 2D only).
  for (const auto& o : structure::kObservables)
    if (o.id != structure::Observable::structure && s.observe.observables.has(o.id)) refuse(o.key);
  if (s.observe.trajectory) refuse("observe.trajectory");
  if (s.observe.snapshot && lookup(root, "observe.snapshot")) refuse("observe.snapshot");
  s.observe.snapshot = false;
  if (s.observe.particle_files) refuse("observe.particle_files");
  if (!s.initial_configuration.empty()) refuse("initial.configuration");
  for (const Target& t : s.run.target)
    if (t.key == "g_contact" || t.key == "S_k_min") refuse("run.target");
}

// The smallest N from which the lattice start prepares every area fraction up to
// kMaxPreparableAreaFraction (engine::lattice_area_fraction_limit, computed for every N up to
// 20000; above, the near-hexagonal lattices only get closer to close packing).
constexpr int kLatticeAlwaysFitsN = 141;
constexpr double kMaxCells = 1e8, kMaxCellsPerDisk = 64;

Scene build_scene(const Context& ctx, const toml::table& root) {
  check_known(ctx, root, "");
  Scene s;
  for (const auto& k : scene_keys()) {
    const toml::node* n = lookup(root, k.key);
    if (k.type == table) {
      if (n && k.presence.engage) k.presence.engage(s);
      continue;
    }
    if (k.dimension != 0 && k.dimension != s.model.dimension) {
      if (n)
        throw InputError(std::string(k.key) + " is not a key of system.dimension = " +
                         std::to_string(s.model.dimension) + ": use " + std::string(k.instead) +
                         where(ctx, k.key, n));
      continue;
    }
    if (!n) {
      if (k.required)
        throw InputError("missing required key " + std::string(k.key) + " (" + expectation(k) +
                         ")" + (ctx.is_file ? " in " + ctx.source : ""));
      continue;
    }
    k.field.set(s, convert(ctx, k, *n));
  }
  if (s.model.dimension == 3) refuse_not_in_3d(ctx, root, s);
  // The 3D lattice start holds every phi <= 0.494 from N = 64 on (engine/initial_state3.cpp).
  if (s.model.dimension == 3 && s.model.N < kMinSpheres)
    throw InputError("system.N = " + std::to_string(s.model.N) + " is below " +
                     std::to_string(kMinSpheres) +
                     ", the fewest spheres the 3D start prepares at every volume fraction "
                     "(allowed N >= " +
                     std::to_string(kMinSpheres) + " with system.dimension = 3)" +
                     where(ctx, "system.N", lookup(root, "system.N")));
  // Together N and area_fraction set the box, which the engine's cell grid must cover.
  if (s.model.dimension == 3 && !(s.model.box_length() <= engine::kMaxBoxLength3)) {
    throw InputError("system.N = " + std::to_string(s.model.N) + " at system.volume_fraction = " +
                     format_double(s.model.volume_fraction) + " needs a cube of side " +
                     format_double(std::round(s.model.box_length())) + ", above the " +
                     format_double(engine::kMaxBoxLength3) + " the 3D cell grid supports" +
                     where(ctx, "system.N", lookup(root, "system.N")));
  }
  if (s.model.dimension == 2 && !(s.model.box_length() <= engine::kMaxBoxLength)) {
    const double max_ratio = engine::kMaxBoxLength * engine::kMaxBoxLength / std::numbers::pi;
    throw InputError("system.N = " + std::to_string(s.model.N) +
                     " at system.area_fraction = " + format_double(s.model.area_fraction) +
                     " needs a box of side " + format_double(std::round(s.model.box_length())) +
                     ", above the " + format_double(engine::kMaxBoxLength) +
                     " the cell grid supports: N / area_fraction must stay below " +
                     format_double(std::floor(max_ratio)) +
                     where(ctx, "system.N", lookup(root, "system.N")));
  }
  // A dilute gas in a big box gets a big cell grid (cells of ~2.4 radii, a few bytes each):
  // beyond kMaxCells and kMaxCellsPerDisk it would take gigabytes and minutes to allocate and
  // touch before the first event, so it is refused here (exit 2) instead.
  if (s.model.dimension == 2) {
    engine::CellGrid g;
    g.setup(s.model.box_length(), s.model.N);
    const double cells = static_cast<double>(g.ncells());
    const double most = std::max(kMaxCells, kMaxCellsPerDisk * s.model.N);
    if (cells > most) {
      // nu at which the grid holds `most` cells: cells ~ (L / 2.4)^2 = N pi / (nu 2.4^2).
      const double nu_min = s.model.area_fraction * cells / most;
      char buf[64];
      std::snprintf(buf, sizeof buf, "%.2g", nu_min * 1.01);
      throw InputError(
          "system.area_fraction = " + format_double(s.model.area_fraction) +
          " at system.N = " + std::to_string(s.model.N) + " needs " +
          format_double(std::round(cells)) + " cells of the cell grid (about " +
          format_double(std::round(cells * 17 / 1e9)) + " GB): at most " + format_double(most) +
          " are allowed (1e8, or 64 per disk), i.e. area_fraction >= " + buf + " at this N" +
          where(ctx, "system.area_fraction", lookup(root, "system.area_fraction")));
    }
  }
  // Above the random start's range the disks go on a lattice, and few disks in a square box
  // cannot be that dense (N = 2: at most π/4): refused here, not after seconds of random
  // tries ("cannot place the disks"). Larger N always fit up to kMaxPreparableAreaFraction.
  if (s.model.dimension == 2 && s.model.area_fraction > engine::kRandomStartMaxAreaFraction &&
      s.model.N < kLatticeAlwaysFitsN) {
    const double limit = engine::lattice_area_fraction_limit(s.model.N);
    if (s.model.area_fraction > limit) {
      char buf[32];
      std::snprintf(buf, sizeof buf, "%.4f", std::floor(limit * 1e4) / 1e4);
      throw InputError("system.area_fraction = " + format_double(s.model.area_fraction) +
                       " cannot be prepared at system.N = " + std::to_string(s.model.N) +
                       ": the lattice start reaches at most " + buf +
                       " there (every N >= " + std::to_string(kLatticeAlwaysFitsN) + " reaches " +
                       format_double(kMaxPreparableAreaFraction) + ")" +
                       where(ctx, "system.area_fraction", lookup(root, "system.area_fraction")));
    }
  }
  // The MSD's windows last 64 mean free times (structure/msd.hpp): two of them must fit.
  if (s.observe.observables.has(structure::Observable::msd) && s.run.sample < kMsdMinSample)
    throw InputError("observe.msd = true needs run.sample >= " + format_double(kMsdMinSample) +
                     " (collisions per particle: two windows of 64 mean free times), got " +
                     format_double(s.run.sample) +
                     where(ctx, "run.sample", lookup(root, "run.sample")));
  return s;
}

}  // namespace roughgas::scene_detail
