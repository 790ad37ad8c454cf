// Outputs that cannot be hijacked or mixed, and failures that say
// what happened. Each test fails on the executable before the fix (ROUGHGAS_EXE_OVERRIDE=old)
// and passes after it.
#include <gtest/gtest.h>
#include <sys/stat.h>

#include <algorithm>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "tests/faults/fault_harness.hpp"

namespace roughgas::testing {
namespace {

namespace fs = std::filesystem;

ExeResult run_in(const ScratchDir& d, const std::vector<std::string>& args, bool figures = false,
                 long long file_size_limit = -1) {
  ExeOptions o;
  o.cwd = d.str();
  o.timeout_s = 60;
  o.figures = figures;
  o.file_size_limit = file_size_limit;
  return run_exe(args, o);
}

std::vector<std::string> temporaries(const std::string& dir) {
  std::vector<std::string> t;
  for (const auto& e : fs::recursive_directory_iterator(dir)) {
    const std::string n = e.path().filename().string();
    if (n.find(".tmp") != std::string::npos) t.push_back(e.path().string());
  }
  return t;
}

// ---- 2: user strings are escaped in report.md and report.html ------------------------------
// Markup in `text` that a Markdown renderer would take as HTML: `tag` neither backslash-escaped
// nor inside a code span.
bool live_markup(const std::string& text, const std::string& tag) {
  for (std::size_t p = text.find(tag); p != std::string::npos; p = text.find(tag, p + 1)) {
    if (p > 0 && (text[p - 1] == '\\' || text[p - 1] == '`')) continue;
    return true;
  }
  return false;
}

TEST(Faults, ReportEscapesTheSceneName) {
  ScratchDir d("f2");
  const std::string svg = "<svg onload=alert(1)>";
  write_text(d / (svg + ".toml"), kTiny);
  // figures on: pandoc (when installed) renders report.html.
  const auto r = run_in(d, {"run", svg + ".toml", "--quiet", "--out", "out"}, true);
  ASSERT_EQ(r.code, 0) << describe(r);
  EXPECT_FALSE(live_markup(read_text(d / "out/report.md"), "<svg")) << "report.md: live <svg>";
  EXPECT_EQ(read_text(d / "out/report.html").find("<svg"), std::string::npos)
      << "report.html: live <svg>";
  // <img src=...> in a name must not make pandoc embed the file it names.
  const std::string img = "<img src=secret.png>";
  write_text(d / (img + ".toml"), kTiny);
  fs::create_directories(d / "out2");
  write_text(d / "out2/secret.png", "SECRET-BYTES");
  const auto r2 = run_in(d, {"run", img + ".toml", "--quiet", "--out", "out2"}, true);
  ASSERT_EQ(r2.code, 0) << describe(r2);
  const std::string md = read_text(d / "out2/report.md"), html = read_text(d / "out2/report.html");
  EXPECT_FALSE(live_markup(md, "<img")) << "report.md: live <img>";
  EXPECT_EQ(html.find("U0VDUkVULUJZVEVT"), std::string::npos) << "secret.png was embedded";
  EXPECT_EQ(html.find("<img src=secret"), std::string::npos);
  EXPECT_EQ(html.find("<img src=\"secret"), std::string::npos);
}

// ---- 3: temporaries never follow a planted link -------------------------------------------
TEST(Faults, PlantedLinksAreNotFollowed) {
  ScratchDir d("f3");
  write_text(d / "scene.toml", kTiny);
  write_text(d / "victim.txt", "victim\n");
  write_text(d / "victim2.txt", "victim2\n");
  fs::create_directories(d / "out");
  fs::create_symlink(d / "victim.txt", d / "out/summary.json.tmp");
  fs::create_symlink(d / "victim2.txt", d / "out/.roughgas-write-test");
  const auto r = run_in(d, {"run", "scene.toml", "--quiet", "--out", "out"});
  EXPECT_EQ(read_text(d / "victim.txt"), "victim\n") << "written through out/summary.json.tmp";
  EXPECT_EQ(read_text(d / "victim2.txt"), "victim2\n") << "written through the write probe";
  ASSERT_EQ(r.code, 0) << describe(r);
  EXPECT_FALSE(fs::is_symlink(d / "out/summary.json"));
  EXPECT_TRUE(fs::is_regular_file(d / "out/summary.json"));
}

// ---- 4: outputs never overwrite inputs -----------------------------------------------------
TEST(Faults, OutSetToTheScenesFolderIsRefused) {
  ScratchDir d("f4a");
  fs::create_directories(d / "mine");
  const std::string scene = "# my own comments\n" + kTiny;
  write_text(d / "mine/scene.toml", scene);
  const auto r = run_in(d, {"run", "mine/scene.toml", "--quiet", "--out", "mine"});
  EXPECT_EQ(r.code, 2) << describe(r);
  EXPECT_TRUE(one_line(r.err)) << r.err;
  EXPECT_EQ(read_text(d / "mine/scene.toml"), scene) << "the input scene was overwritten";
  EXPECT_EQ(entries(d / "mine"), std::vector<std::string>{"scene.toml"});
}

TEST(Faults, DefaultFolderComesFromASanitisedStem) {
  ScratchDir d("f4b");
  write_text(d / "...toml", kTiny);
  write_text(d / "scene.toml", "# the user's other scene\n" + kTiny);
  const auto r = run_in(d, {"run", "...toml", "--quiet"});
  EXPECT_EQ(r.code, 0) << describe(r);
  EXPECT_EQ(read_text(d / "scene.toml"), "# the user's other scene\n" + kTiny);
  EXPECT_FALSE(fs::exists(d / "summary.json")) << "results landed in runs/../";
  EXPECT_TRUE(fs::exists(d / "runs/scene/summary.json"));
}

TEST(Faults, MergeIntoItsOwnShardIsRefused) {
  ScratchDir d("f4c");
  write_text(d / "scene.toml", kTiny);
  ASSERT_EQ(run_in(d, {"run", "scene.toml", "--quiet", "--replicas", "0:2", "--out", "a"}).code, 0);
  const std::string before = read_text(d / "a/summary.json");
  const auto r = run_in(d, {"merge", "a", "a", "--quiet"});
  EXPECT_EQ(r.code, 2) << describe(r);
  EXPECT_TRUE(one_line(r.err)) << r.err;
  EXPECT_EQ(read_text(d / "a/summary.json"), before) << "the shard's summary.json was replaced";
}

// ---- 5: one writer per folder --------------------------------------------------------------
TEST(Faults, SecondWriterIntoOneFolderIsRefused) {
  ScratchDir d("f5");
  write_text(d / "long.toml", long_scene());
  write_text(d / "scene.toml", kTiny);
  Child first({"run", "long.toml", "--quiet", "--threads", "1", "--out", "out"}, d.str());
  // The first run holds the folder once its lock names it (old builds: give it a moment).
  wait_for_file(d / "out/.roughgas.lock", 3.0);
  std::this_thread::sleep_for(std::chrono::milliseconds(200));
  const auto second = run_in(d, {"run", "scene.toml", "--quiet", "--out", "out"});
  first.signal_it(SIGTERM);
  first.wait(20);
  EXPECT_EQ(second.code, 2) << describe(second);
  EXPECT_TRUE(one_line(second.err)) << second.err;
  EXPECT_NE(second.err.find("in use"), std::string::npos) << second.err;
  EXPECT_NE(second.err.find("pid " + std::to_string(first.pid())), std::string::npos) << second.err;
  EXPECT_NE(second.err.find("long.toml"), std::string::npos) << second.err;
}

// ---- 6: the completion marker is the last file written -------------------------------------
TEST(Faults, CompletionMarkerIsWrittenLast) {
  ScratchDir d("f6");
  write_text(d / "scene.toml", kTiny);
  fs::create_directories(d / "out");
  LandingOrder order(d / "out");
  ASSERT_TRUE(order.ok());
  const auto r = run_in(d, {"run", "scene.toml", "--quiet", "--out", "out"});
  ASSERT_EQ(r.code, 0) << describe(r);
  const auto names = order.names();
  ASSERT_FALSE(names.empty());
  std::string all;
  for (const auto& n : names) all += n + " ";
  EXPECT_EQ(names.back(), "summary.json") << "landing order: " << all;

  fs::create_directories(d / "sw");
  LandingOrder sweep_order(d / "sw");
  const auto s =
      run_in(d, {"sweep", "scene.toml", "--quiet", "--out", "sw", "--vary", "collision.r=0.4,0.6"});
  ASSERT_EQ(s.code, 0) << describe(s);
  const auto sn = sweep_order.names();
  ASSERT_FALSE(sn.empty());
  all.clear();
  for (const auto& n : sn) all += n + " ";
  EXPECT_EQ(sn.back(), "sweep.json") << "landing order: " << all;
}

// ---- 7: a full disk (RLIMIT_FSIZE, writes fail with EFBIG) ---------------------------------
TEST(Faults, SigtermOnAFullDiskIsAnInterruptionAndLeavesNoTemporary) {
  ScratchDir d("f7a");
  write_text(d / "long.toml", long_scene());
  // Room for the lock and the probe, not for a checkpoint.
  Child run({"run", "long.toml", "--quiet", "--threads", "1", "--out", "out"}, d.str(), 600);
  std::this_thread::sleep_for(std::chrono::milliseconds(700));
  run.signal_it(SIGTERM);
  const int code = run.wait(20);
  const std::string err = run.err();
  EXPECT_EQ(code, 4) << err;
  EXPECT_TRUE(one_line(err)) << err;
  EXPECT_NE(err.find("checkpoint"), std::string::npos) << err;
  for (const auto& t : temporaries(d / "out")) ADD_FAILURE() << "left behind: " << t;
}

TEST(Faults, FullDiskKeepsTheReplicasAndReportFinishesTheFolder) {
  ScratchDir d("f7b");
  // Many sampling instants: timeseries.csv is several times replicas.bin.
  std::string scene = kTiny;
  scene.replace(scene.find("samples = 8"), 11, "samples = 4000");
  scene.replace(scene.find("sample = 10"), 11, "sample = 40");
  write_text(d / "dense-run.toml", scene);
  ASSERT_EQ(run_in(d, {"run", "dense-run.toml", "--quiet", "--out", "probe"}).code, 0);
  const auto bin = fs::file_size(d / "probe/replicas.bin");
  const auto csv = fs::file_size(d / "probe/timeseries.csv");
  ASSERT_GT(csv, bin + 4096) << "the scene no longer makes timeseries.csv the larger file";
  const auto r = run_in(d, {"run", "dense-run.toml", "--quiet", "--out", "out"}, false,
                        static_cast<long long>(bin + (csv - bin) / 2));
  EXPECT_EQ(r.code, 3) << describe(r);
  EXPECT_TRUE(one_line(r.err)) << r.err;
  EXPECT_NE(r.err.find("replicas.bin"), std::string::npos) << "say what is kept: " << r.err;
  for (const auto& t : temporaries(d / "out")) ADD_FAILURE() << "left behind: " << t;
  EXPECT_TRUE(fs::exists(d / "out/replicas.bin"));
  EXPECT_FALSE(fs::exists(d / "out/summary.json"));
  // Space freed: report finishes the folder from replicas.bin.
  const auto rep = run_in(d, {"report", "out"});
  ASSERT_EQ(rep.code, 0) << describe(rep);
  ASSERT_TRUE(fs::exists(d / "out/summary.json"));
  const auto a = nlohmann::json::parse(read_text(d / "out/summary.json"));
  const auto b = nlohmann::json::parse(read_text(d / "probe/summary.json"));
  EXPECT_EQ(a["observables"]["T_tr"]["text"], b["observables"]["T_tr"]["text"]);
  EXPECT_EQ(a["scene"]["name"], "dense-run");
  EXPECT_TRUE(fs::exists(d / "out/report.md"));
}

// A periodic checkpoint that cannot be written (a full disk) is a safety net lost, not a failed
// run: a warning, and the run finishes with its results.
TEST(Faults, PeriodicCheckpointOnAFullDiskWarnsAndTheRunFinishes) {
  ScratchDir d("f7c");
  // 4096 disks: a checkpoint of its two running replicas is about 1 MB, every result file
  // (report.html the largest, about 0.7 MB) below the limit.
  std::string scene = kTiny;
  scene.replace(scene.find("N = 64"), 6, "N = 4096");
  scene.replace(scene.find("sample = 10"), 11, "sample = 300");
  write_text(d / "s.toml", scene);
  Child run(
      {"run", "s.toml", "--quiet", "--threads", "2", "--checkpoint-every", "0.05", "--out", "out"},
      d.str(), 800000);
  const int code = run.wait(120);
  const std::string err = run.err();
  EXPECT_EQ(code, 0) << err;
  EXPECT_NE(err.find("warning: periodic checkpoint not written"), std::string::npos) << err;
  EXPECT_TRUE(fs::exists(d / "out/summary.json"));
  EXPECT_FALSE(fs::exists(d / "out/checkpoint.bin"));
  for (const auto& t : temporaries(d / "out")) ADD_FAILURE() << "left behind: " << t;
}

// ---- 8: a rerun into a used folder ---------------------------------------------------------
TEST(Faults, RerunIntoAUsedFolderIsRefusedUnlessReplaced) {
  ScratchDir d("f8");
  write_text(d / "scene.toml", kTiny);
  ASSERT_EQ(run_in(d, {"run", "scene.toml", "--quiet", "--out", "out", "--set",
                       "observe.particle_files=true"})
                .code,
            0);
  ASSERT_TRUE(fs::exists(d / "out/snapshot.xyz"));
  write_text(d / "out/notes.txt", "mine\n");
  const auto r = run_in(
      d, {"run", "scene.toml", "--quiet", "--out", "out", "--set", "observe.snapshot=false"});
  EXPECT_EQ(r.code, 2) << describe(r);
  EXPECT_TRUE(one_line(r.err)) << r.err;
  EXPECT_NE(r.err.find("out"), std::string::npos) << r.err;
  const auto again = run_in(d, {"run", "scene.toml", "--quiet", "--out", "out", "--set",
                                "observe.snapshot=false", "--replace"});
  ASSERT_EQ(again.code, 0) << describe(again);
  EXPECT_FALSE(fs::exists(d / "out/snapshot.xyz")) << "a stale file of the old run stayed";
  EXPECT_FALSE(fs::exists(d / "out/fig1.png"));
  EXPECT_EQ(read_text(d / "out/notes.txt"), "mine\n") << "--replace removed a user's file";
}

// ---- 10: misleading results and hints -------------------------------------------------------
TEST(Faults, SweepWithACollapsedPointExitsThreeAndNamesIt) {
  ScratchDir d("f10a");
  // Nearly smooth disks at r = 0.5 without the TC model: this replica hits the collapse guard.
  write_text(d / "scene.toml",
             read_text(std::string(ROUGHGAS_SOURCE_DIR) + "/scenes/hard/almost-smooth.toml"));
  const auto r =
      run_in(d, {"sweep", "scene.toml", "--quiet", "--out", "sw", "--set", "system.N=256", "--set",
                 "run.equilibrate=5", "--set", "run.sample=10", "--set", "run.seed=1", "--set",
                 "run.replicas=1", "--set", "observe.bootstrap=0", "--vary", "collision.r=0.5"});
  ASSERT_FALSE(r.timed_out);
  const auto sw = nlohmann::json::parse(read_text(d / "sw/r=0.5/summary.json"));
  ASSERT_EQ(sw["replica_failures"].size(), 1u) << "the scene no longer collapses: " << sw.dump();
  EXPECT_EQ(r.code, 3) << describe(r);
  EXPECT_NE(r.err.find("point 0"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("collision.r=0.5"), std::string::npos) << r.err;
}

TEST(Faults, ResumeHintIsACommandThatWorks) {
  ScratchDir d("f10b");
  write_text(d / "scene.toml", long_scene());
  Child run({"run", "scene.toml", "--quiet", "--threads", "1", "--out", "out", "--set",
             "collision.r=0.6", "--set", "observe.histograms=[\"v\"]", "--replicas", "3"},
            d.str());
  std::this_thread::sleep_for(std::chrono::milliseconds(600));
  run.signal_it(SIGINT);
  ASSERT_EQ(run.wait(20), 4) << run.err();
  const std::string err = run.err();
  const auto at = err.find("continue with: ");
  ASSERT_NE(at, std::string::npos) << err;
  std::string line = err.substr(at + 15);
  line = line.substr(0, line.find('\n'));
  auto words = shell_split(line);
  ASSERT_GE(words.size(), 3u) << line;
  words.erase(words.begin());  // the program, as this test started it
  // Accepted: it runs on (not refused with exit 2) until stopped again, and checkpoints again.
  Child resumed(words, d.str());
  std::this_thread::sleep_for(std::chrono::milliseconds(1200));
  resumed.signal_it(SIGINT);
  EXPECT_EQ(resumed.wait(20), 4) << "the hint '" << line << "' was refused: " << resumed.err();
}

TEST(Faults, ReportOfACorruptSummaryIsBadInput) {
  ScratchDir d("f10c");
  fs::create_directories(d / "out");
  write_text(d / "out/summary.json", "{\"schema_version\": 2, \"version\": ");
  const auto r = run_in(d, {"report", "out"});
  EXPECT_EQ(r.code, 2) << describe(r);
  EXPECT_TRUE(one_line(r.err)) << r.err;
  EXPECT_NE(r.err.find("out/summary.json"), std::string::npos) << r.err;
  EXPECT_EQ(r.err.find("[json.exception"), std::string::npos) << "a raw parser message: " << r.err;
}

TEST(Faults, MergeOverlapNamesTheShardsRanges) {
  ScratchDir d("f10d");
  std::string scene = kTiny;
  scene.replace(scene.find("replicas = 2"), 12, "replicas = 4");
  write_text(d / "scene.toml", scene);
  ASSERT_EQ(run_in(d, {"run", "scene.toml", "--quiet", "--replicas", "0:2", "--out", "a"}).code, 0);
  ASSERT_EQ(run_in(d, {"run", "scene.toml", "--quiet", "--replicas", "1:3", "--out", "b"}).code, 0);
  const auto r = run_in(d, {"merge", "m", "a", "b", "--quiet"});
  EXPECT_EQ(r.code, 2) << describe(r);
  EXPECT_NE(r.err.find("0:2"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("1:3"), std::string::npos) << r.err;
  EXPECT_EQ(r.err.find("2:1"), std::string::npos) << "an inverted range: " << r.err;
}

TEST(Faults, ReadmeRangeTableStatesTheEnforcedUpperBounds) {
  ScratchDir d("f10e");
  write_text(d / "scene.toml", kTiny);
  const std::string readme = read_text(std::string(ROUGHGAS_SOURCE_DIR) + "/README.md");
  for (const std::string kv : {"collision.tc=2e12", "run.sample=2e9", "observe.range=2e6"}) {
    const auto r = run_in(d, {"theory", "scene.toml", "--set", kv});
    ASSERT_EQ(r.code, 2) << kv << ": " << describe(r);
    const auto a = r.err.find("allowed "), b = r.err.find(" (from");
    ASSERT_TRUE(a != std::string::npos && b != std::string::npos && b > a) << r.err;
    const std::string allowed = r.err.substr(a + 8, b - a - 8);
    const std::string key = kv.substr(0, kv.find('='));
    const auto row = readme.find("| `" + key + "` |");
    ASSERT_NE(row, std::string::npos) << key;
    const std::string line = readme.substr(row, readme.find('\n', row) - row);
    EXPECT_NE(line.find("| " + allowed + " |"), std::string::npos)
        << "README's row for " << key << " does not say the enforced range " << allowed << ":\n"
        << line;
  }
}

}  // namespace
}  // namespace roughgas::testing
