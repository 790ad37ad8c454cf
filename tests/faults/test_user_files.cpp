// Nothing a user made is ever lost, and every phase of every command honours a signal. Each
// test fails on the executable before the fix (ROUGHGAS_EXE_OVERRIDE=/path/to/old/roughgas).
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <thread>
#include <vector>

#include "tests/faults/fault_harness.hpp"

namespace roughgas::testing {
namespace {

namespace fs = std::filesystem;

ExeResult run_in(const ScratchDir& d, const std::vector<std::string>& args, double limit_s = 60) {
  ExeOptions o;
  o.cwd = d.str();
  o.timeout_s = limit_s;
  return run_exe(args, o);
}

// Waits until the child's stderr holds `text` (a phase marker), at most timeout_s.
bool wait_for_stderr(const Child& c, const std::string& text, double timeout_s) {
  const auto t0 = std::chrono::steady_clock::now();
  while (std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() < timeout_s) {
    if (c.err().find(text) != std::string::npos) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  return false;
}

std::string with(std::string scene, const std::string& from, const std::string& to) {
  scene.replace(scene.find(from), from.size(), to);
  return scene;
}

// A replica count whose results cannot fit is refused with the bytes it needs, before the
// ensemble allocates anything (it was a bare std::bad_alloc).
TEST(UserFiles, HugeReplicaCountIsRefusedWithTheByteFigure) {
  ScratchDir d("uf-memory");
  const auto r = run_in(d, {"run", std::string(ROUGHGAS_SOURCE_DIR) + "/scenes/demo.toml",
                            "--replicas", "100000000", "--set", "system.N=2", "--out", "out"});
  EXPECT_EQ(r.code, 2) << describe(r);
  EXPECT_TRUE(one_line(r.err)) << r.err;
  EXPECT_EQ(r.err.find("bad_alloc"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("byte"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(d / "out"));
}

// A sweep holds the lock of every point folder: a run started meanwhile in one of them is
// refused (it used to finish there, and the sweep then overwrote it and exited 0).
TEST(UserFiles, SweepLocksItsPointFolders) {
  ScratchDir d("uf-sweep");
  const std::string scene = scene_file(d, kTiny);
  // Point 1 runs until stopped; point 2 is the folder the other run aims at.
  Child sweep({"sweep", scene, "--vary", "run.sample=1e8,10", "--out", "S"}, d.str());
  ASSERT_TRUE(wait_for_stderr(sweep, "point 1/2", 30)) << sweep.err();
  const auto other = run_in(d, {"run", scene, "--set", "run.sample=10", "--out", "S/sample=10"});
  EXPECT_EQ(other.code, 2) << describe(other);
  EXPECT_TRUE(one_line(other.err)) << other.err;
  EXPECT_NE(other.err.find("S/sample=10"), std::string::npos) << other.err;
  EXPECT_FALSE(fs::exists(d / "S/sample=10/summary.json"));
  sweep.signal_it(SIGTERM);
  EXPECT_EQ(sweep.wait(20), 4) << sweep.err();
}

// A run growing toward run.target keeps its finished batches on a signal: `report DIR`
// finishes the folder from them (nothing was kept).
TEST(UserFiles, TargetRunKeepsFinishedBatchesOnASignal) {
  ScratchDir d("uf-target");
  std::string s = with(kTiny, "sample = 10", "sample = 400");
  s = with(s, "[observe]", "target = [\"T_tr=0.00001%\"]\nmax_replicas = 64\n[observe]");
  const std::string scene = scene_file(d, s);
  Child c({"run", scene, "--out", "out", "--threads", "2"}, d.str());
  // The second batch has begun: the first one's replicas are finished.
  ASSERT_TRUE(wait_for_stderr(c, "replicas 2..", 60)) << c.err();
  c.signal_it(SIGTERM);
  EXPECT_EQ(c.wait(30), 4) << c.err();
  EXPECT_TRUE(fs::exists(d / "out/replicas.bin")) << c.err();
  EXPECT_TRUE(fs::exists(d / "out/scene.toml")) << c.err();
  EXPECT_FALSE(fs::exists(d / "out/summary.json"));
  const auto rep = run_in(d, {"report", "out"});
  EXPECT_EQ(rep.code, 0) << describe(rep);
  EXPECT_TRUE(fs::exists(d / "out/summary.json"));
}

// --replace removes the earlier run's files, optional outputs included (a stale snapshot table
// made the new report show the old run's Fig. 1), and never a folder of the user's.
TEST(UserFiles, ReplaceRemovesStaleOutputsAndKeepsTheUsersFolders) {
  ScratchDir d("uf-replace");
  const std::string scene = scene_file(d, kTiny);
  ASSERT_EQ(run_in(d, {"run", scene, "--seed", "7", "--out", "out"}).code, 0);
  ASSERT_TRUE(fs::exists(d / "out/snapshot_figure.csv"));
  fs::create_directories(d / "out/figures");
  write_text(d / "out/figures/mine.txt", "a user's own file\n");
  const auto r = run_in(d, {"run", scene, "--replace", "--seed", "8", "--set",
                            "observe.snapshot=false", "--out", "out"});
  ASSERT_EQ(r.code, 0) << describe(r);
  EXPECT_FALSE(fs::exists(d / "out/snapshot_figure.csv"));
  EXPECT_EQ(read_text(d / "out/figures/mine.txt"), "a user's own file\n");
}

// A file named like the lock is never clobbered or removed: the scene itself, or any file.
TEST(UserFiles, AFileNamedLikeTheLockIsNeverDeleted) {
  ScratchDir d("uf-lock");
  fs::create_directories(d / "DIR");
  write_text(d / "DIR/.roughgas.lock", kTiny);
  auto r = run_in(d, {"run", "DIR/.roughgas.lock", "--out", "DIR"});
  EXPECT_EQ(r.code, 2) << describe(r);
  EXPECT_TRUE(one_line(r.err)) << r.err;
  EXPECT_EQ(read_text(d / "DIR/.roughgas.lock"), kTiny);
  // Not the input, still not roughgas's.
  const std::string scene = scene_file(d, kTiny);
  fs::create_directories(d / "E");
  write_text(d / "E/.roughgas.lock", "my notes\n");
  r = run_in(d, {"run", scene, "--out", "E"});
  EXPECT_EQ(r.code, 2) << describe(r);
  EXPECT_EQ(read_text(d / "E/.roughgas.lock"), "my notes\n");
}

// `report` rebuilding a folder from replicas.bin stops on SIGTERM (exit 4, no summary.json);
// it ran on to the end (30 s and more with 1e5 bins).
TEST(UserFiles, ReportStopsOnSigtermWhileRebuilding) {
  ScratchDir d("uf-report");
  const std::string scene = scene_file(d, with(kTiny, "[observe]", "[observe]\nbins = 100000"));
  {
    // The run's own analysis is long: stopped once replicas.bin is saved.
    Child run({"run", scene, "--out", "out"}, d.str());
    ASSERT_TRUE(wait_for_file(d / "out/replicas.bin", 60)) << run.err();
    run.signal_it(SIGTERM);
    ASSERT_EQ(run.wait(30), 4) << run.err();
  }
  ASSERT_FALSE(fs::exists(d / "out/summary.json"));
  Child rep({"report", "out"}, d.str());
  ASSERT_TRUE(wait_for_file(d / "out/.roughgas.lock", 30)) << rep.err();
  std::this_thread::sleep_for(std::chrono::milliseconds(200));
  rep.signal_it(SIGTERM);
  EXPECT_EQ(rep.wait(8), 4) << rep.err();
  EXPECT_FALSE(fs::exists(d / "out/summary.json"));
}

// SIGHUP (a closed terminal) stops a run like SIGTERM: a checkpoint, exit 4 (it was killed).
TEST(UserFiles, SighupCheckpointsLikeSigterm) {
  ScratchDir d("uf-hup");
  const std::string scene = scene_file(d, long_scene());
  Child c({"run", scene, "--out", "out"}, d.str());
  ASSERT_TRUE(wait_for_file(d / "out/.roughgas.lock", 30)) << c.err();
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  c.signal_it(SIGHUP);
  EXPECT_EQ(c.wait(20), 4) << c.err();
  EXPECT_TRUE(fs::exists(d / "out/checkpoint.bin")) << c.err();
}

// Output that cannot be written is an error (it exited 0 with the theory lost).
TEST(UserFiles, StdoutThatCannotBeWrittenIsAnError) {
  ScratchDir d("uf-full");
  const std::string scene = scene_file(d, kTiny);
  const std::string cmd =
      std::string(exe_path()) + " theory " + scene + " > /dev/full 2> " + (d / "err");
  const int st = std::system(cmd.c_str());
  ASSERT_TRUE(WIFEXITED(st));
  EXPECT_NE(WEXITSTATUS(st), 0);
  EXPECT_TRUE(one_line(read_text(d / "err"))) << read_text(d / "err");
}

// Waits until `path` exists (empty or not), at most timeout_s.
bool wait_for(const std::string& path, double timeout_s) {
  const auto t0 = std::chrono::steady_clock::now();
  while (std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() < timeout_s) {
    if (fs::exists(path)) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  return false;
}

// A gnuplot that answers --version and, once `slow_when` exists, marks `marker` and takes two
// seconds per figure (a report long enough to be interrupted). Returns the PATH for the child.
std::string slow_gnuplot(const ScratchDir& d, const std::string& slow_when,
                         const std::string& marker) {
  fs::create_directories(d / "bin");
  write_text(d / "bin/gnuplot",
             "#!/bin/sh\n"
             "if [ \"$1\" = --version ]; then echo 'gnuplot 5.4 patchlevel 2'; exit 0; fi\n"
             "if [ -e '" +
                 slow_when + "' ]; then : > '" + marker +
                 "'; sleep 2; fi\n"
                 "cat > /dev/null; exit 0\n");
  fs::permissions(d / "bin/gnuplot", fs::perms::owner_all);
  return (d / "bin") + ":/usr/bin:/bin";
}

// A signal during the sweep's own report: exit 4 and no sweep.json (it ended with exit 0 and
// the completion marker over a report cut short).
TEST(UserFiles, SignalInTheSweepReportLeavesNoCompletionMarker) {
  ScratchDir d("uf-sweep-report");
  const std::string scene = scene_file(d, kTiny);
  const std::string path = slow_gnuplot(d, d / "S/sweep.csv", d / "in-report");
  Child c({"sweep", scene, "--vary", "run.sample=10,12", "--out", "S"}, d.str(), -1, path);
  ASSERT_TRUE(wait_for(d / "in-report", 60)) << c.err();
  c.signal_it(SIGTERM);
  EXPECT_EQ(c.wait(30), 4) << c.err();
  EXPECT_FALSE(fs::exists(d / "S/sweep.json"));
}

// `report` of a complete folder stops on SIGTERM with exit 4 (it finished and said done).
TEST(UserFiles, ReportOfACompleteFolderHonoursSigterm) {
  ScratchDir d("uf-report-done");
  const std::string scene = scene_file(d, kTiny);
  ASSERT_EQ(run_in(d, {"run", scene, "--out", "out"}).code, 0);
  const std::string path = slow_gnuplot(d, d / "slow", d / "in-report");
  write_text(d / "slow", "");
  Child c({"report", "out"}, d.str(), -1, path);
  ASSERT_TRUE(wait_for(d / "in-report", 60)) << c.err();
  c.signal_it(SIGTERM);
  EXPECT_EQ(c.wait(30), 4) << c.err();
}

// `sweep --replace` never removes a point folder another roughgas is writing (it deleted the
// running command's folder).
TEST(UserFiles, ReplaceKeepsAPointFolderInUse) {
  ScratchDir d("uf-replace-busy");
  const std::string scene = scene_file(d, kTiny);
  Child run({"run", scene, "--set", "run.sample=1e8", "--out", "S/sample=10"}, d.str());
  ASSERT_TRUE(wait_for_file(d / "S/sample=10/.roughgas.lock", 30)) << run.err();
  const auto r = run_in(d, {"sweep", scene, "--vary", "run.sample=10", "--replace", "--out", "S"});
  EXPECT_EQ(r.code, 2) << describe(r);
  EXPECT_TRUE(one_line(r.err)) << r.err;
  EXPECT_TRUE(fs::exists(d / "S/sample=10/.roughgas.lock"));
  run.signal_it(SIGTERM);
  EXPECT_EQ(run.wait(20), 4) << run.err();
  EXPECT_TRUE(fs::exists(d / "S/sample=10/checkpoint.bin")) << run.err();
}

}  // namespace
}  // namespace roughgas::testing
