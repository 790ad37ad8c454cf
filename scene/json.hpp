#pragma once
// The resolved scene as JSON (the "scene" of summary.json), both ways.
#include <nlohmann/json_fwd.hpp>

#include "scene/scene.hpp"

namespace roughgas {

// The resolved scene, defaults filled in, same nesting as the TOML; absent optional tables
// ([driving.*], [initial]) are absent. Adds "name" (and "source" when known), and
// observe.skipped_histograms = ["omega"] when omega is asked for in a scene without rotation.
nlohmann::json scene_to_json(const Scene& scene);

// The inverse of scene_to_json: scene_to_json(scene_from_json(j)) == j for any j that
// scene_to_json wrote. Validated like a scene file, so a bad, unknown or missing value throws
// InputError naming the key. "name" and "source" become Scene::name and Scene::source_path;
// observe.skipped_histograms is derived and ignored.
Scene scene_from_json(const nlohmann::json& resolved);

namespace app {
using roughgas::scene_from_json;
using roughgas::scene_to_json;
}  // namespace app

}  // namespace roughgas
