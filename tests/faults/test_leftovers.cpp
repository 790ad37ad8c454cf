// What a killed run leaves and the texts of odd inputs: temporaries of a SIGKILLed roughgas
// are removed (and said) by the next command in the folder, a one-replica error text quotes
// no NaN, and a key defined twice is named as the file spells it. Each test fails on the
// executable before the fix (ROUGHGAS_EXE_OVERRIDE=old).
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <string>
#include <thread>
#include <vector>

#include "tests/faults/fault_harness.hpp"

namespace roughgas::testing {
namespace {

namespace fs = std::filesystem;

ExeResult run_here(const ScratchDir& d, const std::vector<std::string>& args) {
  ExeOptions o;
  o.cwd = d.str();
  o.timeout_s = 60;
  return run_exe(args, o);
}

// Temporaries as write_file_atomic names them (".NAME.tmp-XXXXXX"), as a SIGKILL between
// writing and renaming leaves them; a user's hidden file of that shape but another name stays.
TEST(Leftovers, TemporariesOfAKilledRunAreRemovedByTheNextCommand) {
  ScratchDir d("leftover-tmp");
  const std::string scene = scene_file(d, kTiny);
  ASSERT_EQ(run_here(d, {"run", scene, "--quiet", "--out", "out"}).code, 0);
  const std::vector<std::string> stale = {".summary.json.tmp-a1B2c3", ".fig1.png.tmp-Zz9Yy8",
                                          ".trajectory-0.xyz.tmp-000000"};
  for (const auto& t : stale) write_text(d / ("out/" + t), "half written");
  write_text(d / "out/.my-notes.tmp-abcdef", "mine");
  const auto r = run_here(d, {"report", "out"});
  EXPECT_EQ(r.code, 0) << describe(r);
  for (const auto& t : stale) EXPECT_FALSE(fs::exists(d / ("out/" + t))) << t << " left";
  EXPECT_TRUE(fs::exists(d / "out/.my-notes.tmp-abcdef"));
  EXPECT_NE(r.err.find("removed 3 temporary files"), std::string::npos) << r.err;
  EXPECT_TRUE(fs::exists(d / "out/summary.json"));
}

// manifest.json lists every file the run wrote, and --replace removes exactly those: a file of
// the user's named like roughgas's (fig_notes.txt, a structure_mine.csv) added to the folder
// later stays, while the old run's optional outputs (the snapshot table) go.
TEST(Replace, RemovesExactlyTheFilesTheManifestLists) {
  ScratchDir d("replace-manifest");
  const std::string scene = scene_file(d, kTiny);
  ASSERT_EQ(run_here(d, {"run", scene, "--quiet", "--seed", "7", "--out", "out"}).code, 0);
  const auto m = nlohmann::json::parse(read_text(d / "out/manifest.json"));
  ASSERT_TRUE(m.contains("files")) << m.dump();
  std::vector<std::string> listed = m["files"].get<std::vector<std::string>>();
  for (const char* f : {"summary.json", "replicas.bin", "scene.toml", "report.md", "manifest.json",
                        "snapshot_figure.csv", "replicas.csv"})
    EXPECT_NE(std::find(listed.begin(), listed.end(), f), listed.end()) << f << " not listed";
  for (const auto& f : listed) EXPECT_TRUE(fs::exists(d / ("out/" + f))) << f;
  for (const auto& e : entries(d / "out")) {
    if (e == ".roughgas.lock") continue;
    EXPECT_NE(std::find(listed.begin(), listed.end(), e), listed.end()) << e << " unlisted";
  }
  write_text(d / "out/fig_notes.txt", "mine\n");
  write_text(d / "out/structure_mine.csv", "mine\n");
  const auto r = run_here(d, {"run", scene, "--quiet", "--replace", "--seed", "8", "--set",
                              "observe.snapshot=false", "--out", "out"});
  ASSERT_EQ(r.code, 0) << describe(r);
  EXPECT_EQ(read_text(d / "out/fig_notes.txt"), "mine\n");
  EXPECT_EQ(read_text(d / "out/structure_mine.csv"), "mine\n");
  EXPECT_FALSE(fs::exists(d / "out/snapshot_figure.csv"));
  EXPECT_TRUE(fs::exists(d / "out/summary.json"));
  // An older manifest without a list: --replace removes roughgas's entries as before.
  auto old = nlohmann::json::parse(read_text(d / "out/manifest.json"));
  old.erase("files");
  write_text(d / "out/manifest.json", old.dump());
  const auto r2 = run_here(d, {"run", scene, "--quiet", "--replace", "--out", "out"});
  ASSERT_EQ(r2.code, 0) << describe(r2);
  EXPECT_TRUE(fs::exists(d / "out/summary.json"));
}

// A run growing toward run.target checkpoints like any other: SIGTERM in its second batch,
// then --resume, ends in the same replicas, batches and observables as an uninterrupted run
// (it kept only the finished batch, and --resume found no checkpoint).
TEST(Targets, AResumedTargetRunEndsInTheSameBits) {
  ScratchDir d("target-resume");
  const std::string scene = scene_file(d, kTiny);
  const std::vector<std::string> base = {
      "run",          scene,      "--threads",       "2",     "--set",
      "system.N=256", "--set",    "run.sample=3000", "--set", "run.max_replicas=8",
      "--target",     "T_tr=0.1%"};
  auto with = [&](std::vector<std::string> extra) {
    auto a = base;
    a.insert(a.end(), extra.begin(), extra.end());
    return a;
  };
  ASSERT_EQ(run_here(d, with({"--quiet", "--out", "whole"})).code, 0);
  {
    Child c(with({"--out", "cut"}), d.str());
    bool second = false;
    for (int i = 0; i < 600 && !second; ++i) {
      second = c.err().find("replicas 2..") != std::string::npos;
      if (!second) std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    ASSERT_TRUE(second) << c.err();
    std::this_thread::sleep_for(std::chrono::milliseconds(200));
    c.signal_it(SIGTERM);
    ASSERT_EQ(c.wait(20.0), 4) << c.err();
  }
  ASSERT_FALSE(fs::exists(d / "cut/summary.json"));
  const auto r = run_here(d, with({"--quiet", "--resume", "cut"}));
  ASSERT_EQ(r.code, 0) << describe(r);
  const auto a = nlohmann::json::parse(read_text(d / "whole/summary.json"));
  const auto b = nlohmann::json::parse(read_text(d / "cut/summary.json"));
  EXPECT_EQ(a["target"]["batches"], b["target"]["batches"]);
  EXPECT_EQ(a["replicas"], b["replicas"]);
  for (const auto& [key, o] : a["observables"].items()) {
    ASSERT_TRUE(b["observables"].contains(key)) << key;
    EXPECT_EQ(o["value"], b["observables"][key]["value"]) << key;
    EXPECT_EQ(o["text"], b["observables"][key]["text"]) << key;
  }
  for (const char* f : {"growth.json", "growth.bin", "checkpoint.bin"})
    EXPECT_FALSE(fs::exists(d / ("cut/" + std::string(f)))) << f << " left";
}

// One replica has no replica spread: the method says so instead of "replica-spread SE (nan)".
TEST(Texts, OneReplicaQuotesNoNan) {
  ScratchDir d("text-nan");
  const std::string scene = scene_file(d, kTiny);
  const auto r = run_here(d, {"run", scene, "--quiet", "--out", "out", "--replicas", "1"});
  ASSERT_EQ(r.code, 0) << describe(r);
  for (const char* f : {"summary.json", "report.md"}) {
    const std::string text = read_text(d / ("out/" + std::string(f)));
    EXPECT_EQ(text.find("(nan)"), std::string::npos) << f;
    EXPECT_EQ(text.find("SE (nan"), std::string::npos) << f;
  }
}

// toml++ garbled a quoted key defined twice ('"N"N" '): the message names it once.
TEST(Texts, AKeyDefinedTwiceIsNamedAsWritten) {
  ScratchDir d("text-dup");
  std::string text = kTiny;
  text.replace(text.find("N = 64"), 6, "\"N\" = 64\n\"N\" = 65");
  const std::string scene = scene_file(d, text);
  const auto r = run_here(d, {"theory", scene});
  EXPECT_EQ(r.code, 2) << describe(r);
  EXPECT_TRUE(one_line(r.err)) << r.err;
  EXPECT_NE(r.err.find("\"N\" is defined twice"), std::string::npos) << r.err;
  EXPECT_EQ(r.err.find("\"N\"N\""), std::string::npos) << r.err;
}

}  // namespace
}  // namespace roughgas::testing
