#pragma once
// Scene files (TOML) -> validated roughgas::Scene, and back.
//
// Every key, its type, its allowed range and its meaning live in ONE table (scene_keys());
// validation, "did you mean" suggestions, the serializers and the README's key reference
// (scene_reference_markdown()) are all driven by it. Defaults are not repeated there: they
// are the default member values of Scene / engine::Model (ensemble/scene.hpp,
// engine/model.hpp).
//
// Decisions (documented in the key table's meanings as well):
// - system.area_fraction: at/above close packing pi/(2 sqrt 3) ~ 0.9069 is refused as
//   impossible; above kMaxPreparableAreaFraction (0.85) it is refused as "cannot be
//   prepared" (the engine starts from a lattice and melts it).
// - Integer keys accept integer-valued floats (N = 1e4); N = 1.5 or N = 1e30 are errors.
// - run.seed takes a TOML integer (0 .. 2^63-1) or a decimal string for the full uint64 range.
// - observe.histograms takes an array of names, or one string "omega,v" (handy with --set).
//   "omega" in a scene without rotation (r_t = -1, no rotational driving) is accepted; the
//   runner skips it and scene_to_json lists it under observe.skipped_histograms.
// - [initial] present means Scene::initial_given; a key missing from it defaults to 1.
// - --set on a table key: true creates it with defaults, false removes it, an inline table
//   ({f_dr = 50}) replaces it. E.g. --set driving.translational=false.
#include <cstdint>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include <nlohmann/json_fwd.hpp>

#include "scene/input_error.hpp"
#include "scene/scene.hpp"

namespace roughgas::app {

// Above this the lattice start plus melting is not supported (see physics.md, close packing).
inline constexpr double kMaxPreparableAreaFraction = 0.85;

enum class KeyType { table, integer, real, boolean, seed, histograms };

struct KeySpec {
  std::string_view key;  // full dotted key, e.g. "collision.r_t"
  KeyType type;
  bool required;     // leaves: must be given; tables: always present in a Scene
  double min = 0.0;  // numeric range (integer, real, seed)
  double max = 0.0;
  bool min_open = false;  // true: min itself is not allowed
  bool max_open = false;
  bool show_max = true;        // false: upper bound is only a sanity limit, not shown in docs
  std::string_view meaning;    // one line, units; goes into the README
  std::string_view aliases{};  // space-separated names users type instead (for suggestions)

  std::string_view leaf() const { return key.substr(key.rfind('.') + 1); }
};

// The key table, in file order (tables precede their keys).
std::span<const KeySpec> scene_keys();
// nullptr when `dotted` is not a key or table of the scene format.
const KeySpec* find_scene_key(std::string_view dotted);

// Reads, parses and validates; overrides are "KEY=VALUE" strings (from --set), applied in
// order before validation. Scene::name is the file stem, Scene::source_path the path.
// Throws InputError (one line) on any problem.
Scene parse_scene_file(const std::string& path, const std::vector<std::string>& overrides = {});
Scene parse_scene_string(std::string_view toml, const std::vector<std::string>& overrides = {},
                         std::string name = "scene");

// The resolved scene, defaults filled in, same nesting as the TOML; absent optional tables
// ([driving.*], [initial]) are absent. Adds "name" (and "source" when known).
nlohmann::json scene_to_json(const Scene& scene);
// The inverse of scene_to_json (e.g. the "scene" of a summary.json): validated like a scene
// file, so a bad or missing value throws InputError naming the key. "name" and "source"
// become Scene::name and Scene::source_path; observe.skipped_histograms is derived and ignored.
Scene scene_from_json(const nlohmann::json& resolved);
// A complete scene file with every key; parse_scene_string(scene_to_toml(s)) reproduces s.
std::string scene_to_toml(const Scene& scene);
// The key table as Markdown (key, type, default, allowed, meaning) for the README.
std::string scene_reference_markdown();

// Same model, run and observe settings (name and source_path are not compared).
bool same_scene(const Scene& a, const Scene& b);

// Splits "V1,V2,..." (for --vary) at commas outside brackets, braces and quotes, so
// observe.histograms=["v"],["omega","v"] gives two values. Items are trimmed.
std::vector<std::string> split_value_list(std::string_view list);

}  // namespace roughgas::app
