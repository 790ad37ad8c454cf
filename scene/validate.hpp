#pragma once
// Internal to scene/: a parsed TOML tree -> validated Scene, walking the key table. Used by
// the TOML parser (after --set overrides) and by scene_from_json (JSON turned into TOML).
#include <string>
#include <vector>

#include <toml++/toml.h>

#include "scene/scene.hpp"

namespace roughgas::scene_detail {

// Where the values came from, for the " (at FILE:LINE)" / " (from --set K=V)" of messages.
struct Context {
  std::string source;  // file name or "scene", for locations
  bool is_file = false;
  std::vector<std::string> override_texts;  // "--set" text per overridden key
  std::vector<std::string> override_keys;
};

// Refuses unknown keys and tables, missing required keys, wrong types and values out of
// range with one-line InputErrors naming the key; fills the rest from Scene's defaults.
Scene build_scene(const Context& ctx, const toml::table& root);

}  // namespace roughgas::scene_detail
