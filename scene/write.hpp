#pragma once
// A Scene as a TOML scene file, as a fingerprint, and the key table as Markdown.
#include <string>

#include "scene/scene.hpp"

namespace roughgas {

// A complete scene file with every key; parse_scene_string(scene_to_toml(s)) reproduces s.
// The first line names the scene; every key line carries its meaning as a comment.
std::string scene_to_toml(const Scene& scene);

// What checkpoints and replicas.bin record to recognise "the same scene": today exactly
// scene_to_toml(scene) (so a name change counts as another scene). Compare fingerprints only
// with each other; their text is not a format.
std::string scene_fingerprint(const Scene& scene);

// The key table as Markdown (key, type, default, allowed, meaning) for the README.
std::string scene_reference_markdown();

namespace app {
using roughgas::scene_fingerprint;
using roughgas::scene_reference_markdown;
using roughgas::scene_to_toml;
}  // namespace app

}  // namespace roughgas
