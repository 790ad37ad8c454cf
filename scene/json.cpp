#include "scene/json.hpp"

#include <cstdint>
#include <limits>

#include <toml++/toml.h>
#include <nlohmann/json.hpp>

#include "scene/describe.hpp"
#include "scene/input_error.hpp"
#include "scene/keys.hpp"
#include "scene/toml_guard.hpp"
#include "scene/validate.hpp"

namespace roughgas {
namespace {

using scene_detail::expectation;
using scene_detail::utf8_or_replacement;

nlohmann::json json_value(const KeyValue& v) {
  return std::visit([](const auto& x) { return nlohmann::json(x); }, v);
}

// ---------------------------------------------------------------------------------------
// The resolved scene as JSON (scene_to_json's output) -> the same TOML tree the parser sees,
// so scene_from_json validates exactly like a scene file.

constexpr std::string_view kJsonSource = "resolved scene (JSON)";

std::string json_type_name(const nlohmann::json& j) {
  switch (j.type()) {
    case nlohmann::json::value_t::null:
      return "null";
    case nlohmann::json::value_t::boolean:
      return "a boolean";
    case nlohmann::json::value_t::number_integer:
    case nlohmann::json::value_t::number_unsigned:
      return "an integer";
    case nlohmann::json::value_t::number_float:
      return "a float";
    case nlohmann::json::value_t::string:
      return "a string";
    case nlohmann::json::value_t::array:
      return "an array";
    case nlohmann::json::value_t::object:
      return "an object";
    default:
      return "a binary value";
  }
}

[[noreturn]] void fail_json_type(const std::string& key, const nlohmann::json& j,
                                 std::string expected = "") {
  if (const KeySpec* spec = find_scene_key(key); spec && expected.empty())
    expected = expectation(*spec);
  throw InputError(std::string(kJsonSource) + ": " + InputError::one_line(key).substr(0, 80) +
                   " has the wrong type: expected " + (expected.empty() ? "a value" : expected) +
                   ", got " + json_type_name(j));
}

// A JSON value as a TOML node; `key` is the dotted key, for messages.
toml::table json_object_to_toml(const nlohmann::json& obj, const std::string& prefix);

void insert_json(toml::table& tbl, const std::string& leaf, const nlohmann::json& j,
                 const std::string& key) {
  using T = nlohmann::json::value_t;
  switch (j.type()) {
    case T::object:
      tbl.insert_or_assign(leaf, json_object_to_toml(j, key));
      return;
    case T::boolean:
      tbl.insert_or_assign(leaf, j.get<bool>());
      return;
    case T::number_integer:
      tbl.insert_or_assign(leaf, j.get<std::int64_t>());
      return;
    case T::number_unsigned: {
      const auto u = j.get<std::uint64_t>();
      // TOML integers are int64: a larger seed is the decimal string run.seed also accepts.
      if (u > static_cast<std::uint64_t>(std::numeric_limits<std::int64_t>::max()))
        tbl.insert_or_assign(leaf, std::to_string(u));
      else
        tbl.insert_or_assign(leaf, static_cast<std::int64_t>(u));
      return;
    }
    case T::number_float:
      tbl.insert_or_assign(leaf, j.get<double>());
      return;
    case T::string:
      tbl.insert_or_assign(leaf, j.get<std::string>());
      return;
    case T::array: {
      toml::array arr;
      for (const auto& el : j) {
        if (el.is_string())
          arr.push_back(el.get<std::string>());
        else if (el.is_number_integer())
          arr.push_back(el.get<std::int64_t>());
        else if (el.is_number())
          arr.push_back(el.get<double>());
        else if (el.is_boolean())
          arr.push_back(el.get<bool>());
        else
          fail_json_type(key, j);
      }
      tbl.insert_or_assign(leaf, std::move(arr));
      return;
    }
    default:
      fail_json_type(key, j);
  }
}

toml::table json_object_to_toml(const nlohmann::json& obj, const std::string& prefix) {
  toml::table tbl;
  for (const auto& [leaf, value] : obj.items()) {
    const std::string key = prefix.empty() ? leaf : prefix + "." + leaf;
    if (key == "name" || key == "source" || key == "observe.skipped_histograms") continue;
    insert_json(tbl, leaf, value, key);
  }
  return tbl;
}

}  // namespace

nlohmann::json scene_to_json(const Scene& scene) {
  nlohmann::json j = nlohmann::json::object();
  if (!scene.name.empty()) j["name"] = utf8_or_replacement(scene.name);
  if (!scene.source_path.empty()) j["source"] = utf8_or_replacement(scene.source_path);
  for (const auto& k : scene_keys()) {
    if (k.is_table() || !key_present(scene, k)) continue;
    nlohmann::json::json_pointer ptr;
    std::string_view rest = k.key;
    for (auto dot = rest.find('.');; dot = rest.find('.')) {
      ptr /= std::string(rest.substr(0, dot));
      if (dot == std::string_view::npos) break;
      rest = rest.substr(dot + 1);
    }
    j[ptr] = json_value(k.field.get(scene));
  }
  if (scene.observe.hist_omega && !scene.model.has_rotation())
    j["observe"]["skipped_histograms"] = {"omega"};
  return j;
}

Scene scene_from_json(const nlohmann::json& resolved) {
  if (!resolved.is_object()) {
    throw InputError(std::string(kJsonSource) + ": expected a JSON object, got " +
                     json_type_name(resolved));
  }
  const scene_detail::Context ctx{std::string(kJsonSource), false, {}, {}};
  Scene s = scene_detail::build_scene(ctx, json_object_to_toml(resolved, ""));
  auto text = [&](const char* key) -> std::string {
    const auto it = resolved.find(key);
    if (it == resolved.end()) return "";
    if (!it->is_string()) fail_json_type(key, *it, "a string");
    return it->get<std::string>();
  };
  s.name = text("name");
  s.source_path = text("source");
  return s;
}

}  // namespace roughgas
