// The observable registry (structure/registry.hpp): one row per observable drives the scene
// switch, the engine hooks, the summary part and the docs; docs/physics.md's table is the
// generated one, verbatim.
#include <gtest/gtest.h>

#include <fstream>
#include <iterator>
#include <string>

#include "scene/keys.hpp"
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

}  // namespace
}  // namespace roughgas::structure
