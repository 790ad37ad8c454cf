// The key table's accessors: every leaf reads and writes its own member, tables their
// presence, and everything that walks the table (same_scene, the writers) sees each key.
#include <string>
#include <type_traits>
#include <variant>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "scene/parser.hpp"

namespace roughgas {
namespace {

// A valid value for `k` that differs from its value in `s`.
KeyValue other_value(const KeySpec& k, const Scene& s) {
  const KeyValue now = k.field.get(s);
  switch (k.type) {
    case KeyType::integer: {
      const auto v = std::get<std::int64_t>(now);
      return v + 1 <= static_cast<std::int64_t>(k.max) ? v + 1 : v - 1;
    }
    case KeyType::real: {
      const double v = std::get<double>(now);
      const double mid = k.min + 0.5 * (std::min(k.max, 1e3) - k.min);
      return v == mid ? k.min + 0.25 * (std::min(k.max, 1e3) - k.min) : mid;
    }
    case KeyType::seed:
      return std::get<std::uint64_t>(now) + 7;
    case KeyType::boolean:
      return !std::get<bool>(now);
    case KeyType::histograms:
      return std::get<std::vector<std::string>>(now).size() == 1
                 ? std::vector<std::string>{"omega", "v"}
                 : std::vector<std::string>{"v"};
    case KeyType::choice:
      return std::string(std::get<std::string>(now) == k.choices[0] ? k.choices[1] : k.choices[0]);
    case KeyType::path:
      return std::string(std::get<std::string>(now).empty() ? "/nonexistent/start.xyz" : "");
    case KeyType::targets:
      return std::get<std::vector<std::string>>(now).empty()
                 ? std::vector<std::string>{"alpha_omega=0.06", "R=1%"}
                 : std::vector<std::string>{};
    case KeyType::table:
      break;
  }
  return now;
}

// demo.toml with every optional table present.
Scene everything_present() {
  return parse_scene_file(ROUGHGAS_SCENES_DIR "/demo.toml",
                          {"driving.rotational=true", "driving.translational=true", "initial=true",
                           "observe.trajectory=true"});
}

// The same in 3D: the keys of dimension 3 exist only there (what 3D refuses switched off).
Scene spheres_of(Scene s) {
  s.model.dimension = 3;
  s.model.volume_fraction = 0.2;
  s.observe.observables = {};
  s.observe.trajectory.reset();
  s.observe.snapshot = false;
  s.observe.particle_files = false;
  s.run.target.clear();
  return s;
}

TEST(SceneKeyTable, EveryLeafOwnsOneMember) {
  const Scene base2 = everything_present(), base3 = spheres_of(base2);
  for (const auto& k : scene_keys()) {
    const Scene& base = k.dimension == 3 || k.key == "system.dimension" ? base3 : base2;
    if (k.is_table()) {
      EXPECT_FALSE(k.field.get || k.field.set) << k.key;
      continue;
    }
    SCOPED_TRACE(std::string(k.key));
    ASSERT_TRUE(k.field.get && k.field.set);
    Scene s = base;
    const KeyValue v = other_value(k, s);
    ASSERT_NE(v, k.field.get(s));
    k.field.set(s, v);
    EXPECT_EQ(k.field.get(s), v);
    EXPECT_FALSE(same_scene(s, base));
    // Exactly this key changed: no other row reads the same member.
    for (const auto& other : scene_keys()) {
      if (!other.is_table() && &other != &k) {
        EXPECT_EQ(other.field.get(s), other.field.get(base)) << other.key;
      }
    }
    // The writers and the JSON reader see it.
    EXPECT_NE(scene_to_toml(s), scene_to_toml(base));
    EXPECT_NE(scene_to_json(s), scene_to_json(base));
    EXPECT_EQ(scene_to_json(scene_from_json(scene_to_json(s))), scene_to_json(s));
  }
}

TEST(SceneKeyTable, TablePresence) {
  const Scene pristine;
  Scene full;
  for (const auto& k : scene_keys())
    if (k.is_table() && k.presence.engage) k.presence.engage(full);
  EXPECT_TRUE(full.model.rotational && full.model.translational && full.initial_given);
  for (const auto& k : scene_keys()) {
    if (!k.is_table()) continue;
    SCOPED_TRACE(std::string(k.key));
    EXPECT_TRUE(key_present(full, k));
    const bool optional = k.key == "driving" || k.key == "driving.rotational" ||
                          k.key == "driving.translational" || k.key == "initial" ||
                          k.key == "observe.trajectory";
    EXPECT_EQ(key_present(pristine, k), !optional);
    EXPECT_EQ(k.heading, k.key != "driving");
  }
  EXPECT_FALSE(same_scene(pristine, full));
}

TEST(SceneKeyTable, FingerprintIsTheResolvedToml) {
  const Scene s = parse_scene_file(ROUGHGAS_SCENES_DIR "/demo.toml");
  EXPECT_EQ(scene_fingerprint(s), scene_to_toml(s));
  Scene renamed = s;
  renamed.name = "other";
  EXPECT_NE(scene_fingerprint(renamed), scene_fingerprint(s));
}

// The API moved from roughgas::app to roughgas; the old qualified names still work.
TEST(SceneNamespace, OldAppNamesStillWork) {
  static_assert(std::is_same_v<app::InputError, InputError>);
  static_assert(std::is_same_v<app::KeySpec, KeySpec>);
  EXPECT_EQ(&app::parse_scene_file, &parse_scene_file);
  EXPECT_EQ(&app::scene_to_toml, &scene_to_toml);
  EXPECT_EQ(&app::scene_to_json, &scene_to_json);
  EXPECT_EQ(&app::scene_from_json, &scene_from_json);
  EXPECT_EQ(&app::same_scene, &same_scene);
  EXPECT_EQ(app::find_scene_key("run.seed"), find_scene_key("run.seed"));
  EXPECT_EQ(app::kMaxPreparableAreaFraction, kMaxPreparableAreaFraction);
}

}  // namespace
}  // namespace roughgas
