// scene_from_json: the inverse of scene_to_json, validated like a scene file.
#include <filesystem>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "scene/parser.hpp"

namespace roughgas {
namespace {

std::vector<std::filesystem::path> shipped_scenes() {
  std::vector<std::filesystem::path> files;
  for (const char* dir : {ROUGHGAS_SCENES_DIR, ROUGHGAS_SCENES_DIR "/hard"})
    for (const auto& e : std::filesystem::directory_iterator(dir))
      if (e.path().extension() == ".toml") files.push_back(e.path());
  return files;
}

std::string error_of(const nlohmann::json& j) {
  try {
    scene_from_json(j);
  } catch (const InputError& e) {
    return e.what();
  }
  ADD_FAILURE() << "no InputError for " << j.dump();
  return "";
}

nlohmann::json resolved_demo() {
  return scene_to_json(parse_scene_file(ROUGHGAS_SCENES_DIR "/demo.toml"));
}

TEST(SceneFromJson, ShippedScenesRoundTrip) {
  const auto files = shipped_scenes();
  ASSERT_GE(files.size(), 15u);
  for (const auto& f : files) {
    SCOPED_TRACE(f.string());
    const Scene s = parse_scene_file(f.string());
    const nlohmann::json j = scene_to_json(s);
    const Scene back = scene_from_json(j);
    EXPECT_EQ(scene_to_json(back), j);
    EXPECT_EQ(scene_to_toml(back), scene_to_toml(s));
    EXPECT_TRUE(same_scene(back, s));
    EXPECT_EQ(back.name, s.name);
    EXPECT_EQ(back.source_path, s.source_path);
    EXPECT_EQ(back.initial_given, s.initial_given);
    // Through text too, as summary.json is read back.
    EXPECT_EQ(scene_to_json(scene_from_json(nlohmann::json::parse(j.dump()))), j);
  }
}

TEST(SceneFromJson, OptionalTablesAndOddValuesRoundTrip) {
  Scene s = parse_scene_string(
      "[system]\nN = 64\narea_fraction = 0.3\n[collision]\nr = 0.5\nr_t = -1.0\n"
      "[driving.translational]\nf_dr = 3.5\n[initial]\nT_rot = 2.0\n"
      "[run]\nseed = \"18446744073709551615\"\n[observe]\nhistograms = [\"omega\"]\n",
      {}, "odd");
  const nlohmann::json j = scene_to_json(s);
  ASSERT_TRUE(j["observe"].contains("skipped_histograms"));
  const Scene back = scene_from_json(nlohmann::json::parse(j.dump()));
  EXPECT_EQ(scene_to_json(back), j);
  EXPECT_EQ(scene_to_toml(back), scene_to_toml(s));
  EXPECT_EQ(back.run.seed, 18446744073709551615u);
  EXPECT_TRUE(back.initial_given);
  EXPECT_FALSE(back.model.rotational.has_value());
  ASSERT_TRUE(back.model.translational.has_value());
  EXPECT_EQ(back.model.translational->f_dr, 3.5);
  EXPECT_EQ(back.name, "odd");
  EXPECT_TRUE(back.source_path.empty());
}

TEST(SceneFromJson, BadValuesNameTheKey) {
  nlohmann::json j = resolved_demo();
  j["collision"]["r"] = 2.0;
  EXPECT_EQ(error_of(j), "collision.r = 2 is out of range: allowed 0 <= r <= 1");

  j = resolved_demo();
  j["system"].erase("N");
  EXPECT_EQ(error_of(j), "missing required key system.N (an integer N >= 2)");

  j = resolved_demo();
  j["run"]["samples"] = "many";
  EXPECT_EQ(error_of(j),
            "run.samples = \"many\" has the wrong type: expected an integer samples >= 4, got a "
            "string");

  j = resolved_demo();
  j["run"]["replicas"] = nullptr;
  EXPECT_EQ(error_of(j),
            "resolved scene (JSON): run.replicas has the wrong type: expected an integer "
            "replicas >= 1, got null");

  j = resolved_demo();
  j["collision"]["rt"] = 0.5;
  EXPECT_EQ(error_of(j).rfind("unknown key collision.rt (did you mean collision.r_t?)", 0), 0u);

  j = resolved_demo();
  j["name"] = 3;
  EXPECT_EQ(error_of(j),
            "resolved scene (JSON): name has the wrong type: expected a string, got an integer");

  EXPECT_EQ(error_of(nlohmann::json::array()),
            "resolved scene (JSON): expected a JSON object, got an array");
}

}  // namespace
}  // namespace roughgas
