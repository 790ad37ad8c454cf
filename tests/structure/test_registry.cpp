// The observable registry (structure/registry.hpp): one row per observable drives the scene
// switch, the engine hooks, the summary part and the docs; docs/physics.md's table is the
// generated one, verbatim.
#include <gtest/gtest.h>

#include <fstream>
#include <iterator>
#include <string>

#include "scene/input_error.hpp"
#include "scene/keys.hpp"
#include "scene/parse.hpp"
#include "structure/observables.hpp"
#include "structure/registry.hpp"

namespace roughgas::structure {
namespace {

TEST(Registry, DocsTableOfObservablesIsCurrent) {
  std::ifstream in(ROUGHGAS_SOURCE_DIR "/docs/physics.md");
  ASSERT_TRUE(in) << "docs/physics.md not found";
  const std::string doc((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const std::string md = observables_markdown();
  EXPECT_NE(doc.find(md), std::string::npos) << "docs/physics.md's table should read:\n" << md;
}

TEST(Registry, EveryObservableIsASceneSwitchWithItsMeaning) {
  for (const auto& o : kObservables) {
    const KeySpec* k = find_scene_key(o.key);
    ASSERT_NE(k, nullptr) << o.key;
    EXPECT_EQ(k->type, KeyType::boolean);
    EXPECT_EQ(k->meaning, o.meaning);
    Scene s;
    k->field.set(s, true);
    EXPECT_TRUE(s.observe.observables.has(o.id)) << o.key;
    EXPECT_EQ(s.observe.observables, ObservableSet{}.with(o.id));  // and only it
    // Written when off only if older than the registry (outputs of scenes without it keep
    // their bytes).
    EXPECT_EQ(key_present(Scene{}, *k), o.written_when_off) << o.key;
    EXPECT_TRUE(key_present(s, *k)) << o.key;
  }
}

TEST(Registry, EachRequestedObservableGetsItsAccumulatorAndOnlyIt) {
  for (const auto& o : kObservables) {
    Requests q;
    q.on = q.on.with(o.id);
    StructureData d;
    d.start(q, 30.0, 1.0, 1.0, 0.0);
    EXPECT_EQ(d.on(), q.on) << o.key;
    EXPECT_EQ(d.wants_snapshot(), (o.needs & need::snapshots) != 0) << o.key;
  }
  EXPECT_TRUE(needs_of(ObservableSet{}.with(Observable::msd)) & need::unwrapped);
  EXPECT_FALSE(needs_of(ObservableSet{}.with(Observable::structure)) & need::unwrapped);
}

// observe.msd is a scene switch like the others, and refuses a sampled span too short for two
// of its windows with one line naming both keys.
TEST(Registry, MsdSwitchParsesAndRefusesTooShortARun) {
  const std::string base =
      "[system]\nN = 100\narea_fraction = 0.1\n[collision]\nr = 1.0\nr_t = -1.0\n[observe]\nmsd = "
      "true\n";
  const Scene s = parse_scene_string(base);
  EXPECT_TRUE(s.observe.observables.has(Observable::msd));
  EXPECT_FALSE(s.observe.observables.has(Observable::structure));
  try {
    parse_scene_string(base, {"run.sample=100"});
    ADD_FAILURE() << "run.sample = 100 accepted";
  } catch (const InputError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("observe.msd"), std::string::npos) << what;
    EXPECT_NE(what.find("run.sample >= 128"), std::string::npos) << what;
  }
}

}  // namespace
}  // namespace roughgas::structure
