#include "scene/write.hpp"

#include <algorithm>

#include "scene/describe.hpp"
#include "scene/keys.hpp"

namespace roughgas {

using scene_detail::range_text;
using scene_detail::toml_value;
using enum KeyType;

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
  for (const auto& k : scene_keys()) {
    if (k.is_table()) {
      if (!k.heading || !key_present(scene, k)) continue;
      out += "\n[" + std::string(k.key) + "]\n";
      continue;
    }
    if (!key_present(scene, k)) continue;
    std::string line = std::string(k.leaf()) + " = " + toml_value(k.field.get(scene));
    line.resize(std::max<std::size_t>(line.size() + 1, 28), ' ');
    out += line + "# " + std::string(k.meaning.substr(0, k.meaning.find(';'))) + "\n";
  }
  return out;
}

std::string scene_fingerprint(const Scene& scene) {
  return scene_to_toml(scene);
}

std::string scene_reference_markdown() {
  const Scene pristine;
  Scene def;  // defaults come from the struct, with the optional tables engaged
  def.model.rotational.emplace();
  def.model.translational.emplace();
  std::string md =
      "| key | type | default | allowed | meaning |\n"
      "|---|---|---|---|---|\n";
  for (const auto& k : scene_keys()) {
    if (k.is_table()) {
      const char* presence = k.required ? "required" : !key_present(pristine, k) ? "absent" : "—";
      md += "| `[" + std::string(k.key) + "]` | table | " + presence + " | | " +
            std::string(k.meaning) + " |\n";
      continue;
    }
    std::string def_text = k.required ? "required" : toml_value(k.field.get(def));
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
      case choice:
        for (auto c : k.choices)
          allowed += (allowed.empty() ? "\"" : ", \"") + std::string(c) + "\"";
        break;
      case targets:
        allowed = "`KEY=ERROR` or `KEY=ERROR%`, KEY an observable";
        break;
      case path:
        allowed = "a file, relative to the scene file";
        break;
      case table:
        break;
    }
    const char* type = k.type == real                              ? "float"
                       : k.type == boolean                         ? "bool"
                       : k.type == histograms || k.type == targets ? "array of strings"
                       : k.type == choice || k.type == path        ? "string"
                       : k.type == seed                            ? "integer or string"
                                                                   : "integer";
    md += "| `" + std::string(k.key) + "` | " + type + " | `" + def_text + "` | " + allowed +
          " | " + std::string(k.meaning) + " |\n";
  }
  return md;
}

}  // namespace roughgas
