#pragma once
// THE key table of the scene format: every key, its type, its allowed range, its meaning and
// the Scene member it reads and writes. The parser, --set, the validation messages and their
// "did you mean" suggestions, scene_to_toml, scene_to_json, scene_from_json, same_scene and
// the README's key reference all walk this one table; nothing else maps keys to members.
// Defaults are not repeated here: they are the default member values of Scene and
// engine::Model (scene/scene.hpp, engine/model.hpp).
#include <array>
#include <cstdint>
#include <span>
#include <string>
#include <string_view>
#include <variant>
#include <vector>

#include "scene/scene.hpp"

namespace roughgas {

// Above this the lattice start plus melting is not supported (docs/physics.md, close packing).
inline constexpr double kMaxPreparableAreaFraction = 0.85;

// Lower bounds of system.area_fraction and system.q: below them a run cannot finish in
// reasonable time or loses its numbers. A disk crosses about 0.3/sqrt(nu) cells between
// collisions (cells of side ~2.4 in a box of side sqrt(N pi / nu)), 300 at nu = 1e-6, and
// the driving kicks per collision grow as f_dr / nu; spins scale as 1/sqrt(q), so at
// q = 1e-6 they are 1000 times the velocities, and at denormal q their squares overflow.
inline constexpr double kMinAreaFraction = 1e-6;
inline constexpr double kMinInertia = 1e-6;

// run.seed's upper bound, uint64 max (as a bound, not exact).
inline constexpr double kSeedMax = 18446744073709551615.0;

// The names observe.histograms accepts.
inline constexpr std::array<std::string_view, 2> kHistogramNames = {"omega", "v"};

// The names observe.phase accepts, in SnapshotPhase order.
inline constexpr std::array<std::string_view, 4> kPhaseNames = {"time", "after_kick", "before_kick",
                                                                "mid"};

// The observables run.target may name (keys of summary.json's "observables").
inline constexpr std::array<std::string_view, 12> kTargetNames = {
    "T_tr",           "T_rot",          "R",
    "collision_rate", "injection_rate", "dissipation_rate",
    "alpha_omega",    "alpha_v",        "kurtosis_omega",
    "kurtosis_v",     "g_contact",      "S_k_min"};

// choice: one string out of KeySpec::choices; targets: run.target's "KEY=ERROR" strings;
// path: a file name, relative to the scene file ("" = none).
enum class KeyType { table, integer, real, boolean, seed, histograms, choice, targets, path };

// A key's value in the form the key table moves it around: integer keys as int64, real keys
// as double, run.seed as uint64, observe.histograms and run.target as lists of strings, a
// choice as its string.
using KeyValue =
    std::variant<std::int64_t, double, bool, std::uint64_t, std::vector<std::string>, std::string>;

// How a leaf key reads and writes its Scene member.
struct FieldAccess {
  KeyValue (*get)(const Scene&) = nullptr;
  void (*set)(Scene&, const KeyValue&) = nullptr;  // the value has the key's type and range
};

// How a table key is present in a Scene; both nullptr: always present (e.g. [run]).
struct TableAccess {
  bool (*present)(const Scene&) = nullptr;
  void (*engage)(Scene&) = nullptr;  // make it present with defaults (nullptr: nothing to do)
};

struct KeySpec {
  std::string_view key;  // full dotted key, e.g. "collision.r_t"
  KeyType type = KeyType::real;
  bool required = false;  // leaves: must be given; tables: always present in a Scene
  double min = 0.0;       // numeric range (integer, real, seed)
  double max = 0.0;
  bool min_open = false;  // true: min itself is not allowed
  bool max_open = false;
  bool show_max = true;  // false: upper bound is only a sanity limit, not shown in docs
  // system.area_fraction: at/above close packing and above max are refused with their own
  // messages (impossible / cannot be prepared) instead of the plain range message.
  bool packing_limits = false;
  // 2 or 3: the key exists only in that system.dimension (required there when `required`);
  // given in the other dimension it is refused, naming the key that replaces it. 0: any.
  int dimension = 0;
  std::string_view instead{};  // for a dimension key: the key of the other dimension
  bool heading = true;         // tables: scene_to_toml writes "[key]" (false: holds only tables)
  FieldAccess field{};         // leaves
  TableAccess presence{};      // tables; a leaf with one is written only when present
  std::string_view meaning;    // one line, units; goes into the README
  std::string_view aliases{};  // space-separated names users type instead (for suggestions)
  std::span<const std::string_view> choices{};  // choice keys: the allowed strings

  constexpr std::string_view leaf() const { return key.substr(key.rfind('.') + 1); }
  constexpr bool is_table() const { return type == KeyType::table; }
};

// The key table, in file order (tables precede their keys).
std::span<const KeySpec> scene_keys();
// nullptr when `dotted` is not a key or table of the scene format.
const KeySpec* find_scene_key(std::string_view dotted);

// run.target items: "KEY=ERROR" (absolute) or "KEY=ERROR%" (relative), KEY from kTargetNames,
// ERROR > 0. parse_target returns "" and fills `out`, or says what is wrong.
std::string parse_target(std::string_view text, Target& out);
std::string target_text(const Target& t);

// Whether table `k` (for a leaf: the table holding it) is present in `s`.
bool key_present(const Scene& s, const KeySpec& k);

namespace app {
using roughgas::find_scene_key;
using roughgas::KeySpec;
using roughgas::KeyType;
using roughgas::kMaxPreparableAreaFraction;
using roughgas::scene_keys;
}  // namespace app

}  // namespace roughgas
