// libFuzzer target for the scene parser (built by scene/fuzz.cmake with -DROUGHGAS_FUZZ=ON).
// Contract checked: any bytes either give a Scene or an InputError with a one-line message;
// any other exception, crash or sanitizer report is a bug. A parsed scene must also survive
// scene_to_toml -> parse and scene_to_json -> scene_from_json unchanged.
// Lines "#set KEY=VALUE" (TOML comments, so the document is unchanged) become --set
// overrides, so the override path is fuzzed too.
#if defined(ROUGHGAS_FUZZ_TARGET)  // compiled only into roughgas_fuzz_scene

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <string_view>
#include <vector>

#include <nlohmann/json.hpp>

#include "scene/parser.hpp"

namespace {

[[noreturn]] void bug(const char* what, std::string_view detail) {
  std::fprintf(stderr, "fuzz_scene: %s: %.*s\n", what, static_cast<int>(detail.size()),
               detail.data());
  std::abort();
}

std::vector<std::string> overrides_in(std::string_view text) {
  std::vector<std::string> sets;
  std::size_t pos = 0;
  while (pos < text.size() && sets.size() < 8) {
    const std::size_t end = std::min(text.find('\n', pos), text.size());
    const std::string_view line = text.substr(pos, end - pos);
    if (line.starts_with("#set ")) sets.emplace_back(line.substr(5));
    pos = end + 1;
  }
  return sets;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace roughgas;
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  roughgas::Scene scene;
  try {
    scene = parse_scene_string(text, overrides_in(text));
  } catch (const InputError& e) {
    const std::string_view what = e.what();
    if (what.empty() || what.find('\n') != std::string_view::npos) bug("bad message", what);
    return 0;
  }
  // Accepted: the writers must produce something that reads back as the same scene.
  std::string again;
  try {
    again = scene_to_toml(scene);
    const roughgas::Scene back = parse_scene_string(again, {}, scene.name);
    if (!same_scene(scene, back)) bug("round trip changed the scene", again);
    const nlohmann::json resolved = scene_to_json(scene);
    (void)resolved.dump();
    if (!same_scene(scene, scene_from_json(resolved)))
      bug("JSON round trip changed the scene", again);
  } catch (const std::exception& e) {
    bug("writer or round trip threw", std::string(e.what()) + " for\n" + again);
  }
  return 0;
}

#endif
