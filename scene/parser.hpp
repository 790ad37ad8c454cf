#pragma once
// The scene API in one include: scene files (TOML) -> validated roughgas::Scene, and back.
//
//   scene/scene.hpp        the Scene type (engine::Model + RunParams + ObserveParams), same_scene
//   scene/keys.hpp         THE key table: type, range, meaning and Scene member of every key
//   scene/parse.hpp        parse_scene_file, parse_scene_string (with --set overrides)
//   scene/json.hpp         scene_to_json, scene_from_json (the "scene" of summary.json)
//   scene/write.hpp        scene_to_toml, scene_fingerprint, scene_reference_markdown
//   scene/input_error.hpp  InputError: bad input, one line, exit code 2
//
// Every key, its type, its allowed range, its meaning and the member it maps to live in ONE
// table (scene_keys()); validation, "did you mean" suggestions, --set, the writers, the JSON
// reader and the README's key reference (scene_reference_markdown()) are all driven by it.
// Internal to scene/: describe.hpp (message texts), validate.hpp (TOML tree -> Scene),
// toml_guard.hpp (toml++ behind a lexical guard).
//
// The API is in namespace roughgas; roughgas::app::X names the same functions (it used to
// live there).
#include "scene/input_error.hpp"
#include "scene/json.hpp"
#include "scene/keys.hpp"
#include "scene/parse.hpp"
#include "scene/scene.hpp"
#include "scene/write.hpp"
