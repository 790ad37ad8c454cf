#include "scene/scene.hpp"

#include "scene/keys.hpp"

namespace roughgas {

bool same_scene(const Scene& a, const Scene& b) {
  for (const auto& k : scene_keys()) {
    if (k.is_table() ? key_present(a, k) != key_present(b, k) : k.field.get(a) != k.field.get(b))
      return false;
  }
  return true;
}

}  // namespace roughgas
