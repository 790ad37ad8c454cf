#pragma once
// Scene files (TOML) and --set overrides -> validated roughgas::Scene.
//
// Decisions (documented in the key table's meanings as well, scene/keys.cpp):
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
// - A scene is ASCII outside comments (scene/toml_guard.hpp says why).
#include <string>
#include <string_view>
#include <vector>

#include "scene/input_error.hpp"
#include "scene/scene.hpp"

namespace roughgas {

// Reads, parses and validates; overrides are "KEY=VALUE" strings (from --set), applied in
// order before validation. Scene::name is the file stem, Scene::source_path the path.
// Throws InputError (one line) on any problem.
Scene parse_scene_file(const std::string& path, const std::vector<std::string>& overrides = {});
Scene parse_scene_string(std::string_view toml, const std::vector<std::string>& overrides = {},
                         std::string name = "scene");

// Splits "V1,V2,..." (for --vary) at commas outside brackets, braces and quotes, so
// observe.histograms=["v"],["omega","v"] gives two values. Items are trimmed.
std::vector<std::string> split_value_list(std::string_view list);

namespace app {
using roughgas::parse_scene_file;
using roughgas::parse_scene_string;
using roughgas::split_value_list;
}  // namespace app

}  // namespace roughgas
