// A signal stops every phase within about a second, and values that cannot
// finish in reasonable time are refused as bad input. Each test fails on the executable before
// the fix (ROUGHGAS_EXE_OVERRIDE=old: it keeps running, or blocks, and is killed at the limit).
#include <gtest/gtest.h>
#include <sys/stat.h>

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

ExeResult run_quick(const ScratchDir& d, const std::vector<std::string>& args, double limit_s) {
  ExeOptions o;
  o.cwd = d.str();
  o.timeout_s = limit_s;
  return run_exe(args, o);
}

// Starts `args` in the background, sends SIGTERM after `delay_s`, and expects an exit within
// `within_s` with code 4 (interrupted) or 3, and no result in out/ (summary.json is the result;
// a checkpoint or replicas.bin may stay).
void expect_prompt_stop(const ScratchDir& d, const std::vector<std::string>& args, double delay_s,
                        double within_s = 2.0) {
  Child c(args, d.str());
  std::this_thread::sleep_for(std::chrono::duration<double>(delay_s));
  // Still running: the phase under test takes long enough to be interrupted.
  int st = 0;
  ASSERT_EQ(waitpid(c.pid(), &st, WNOHANG), 0) << "finished before the signal: " << c.err();
  const auto t0 = std::chrono::steady_clock::now();
  c.signal_it(SIGTERM);
  const int code = c.wait(within_s);
  const double took = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  EXPECT_TRUE(code == 4 || code == 3) << "exit " << code << " after " << took
                                      << " s (-1: still running, killed)\nstderr: " << c.err();
  EXPECT_LT(took, within_s);
  EXPECT_FALSE(fs::exists(d / "out/summary.json"));
}

// f_dr = 1e12 (the allowed maximum): kicks by the billion between collisions.
TEST(Signals, SigtermStopsAKickOnlyStretch) {
  ScratchDir d("sig-kicks");
  const std::string scene = scene_file(d, kTiny);
  expect_prompt_stop(
      d, {"run", scene, "--quiet", "--out", "out", "--set", "driving.rotational.f_dr=1e12"}, 1.5);
}

// q and area_fraction at denormal size ran for 12 minutes deaf to SIGTERM: now bad input.
TEST(Signals, DenormalQAndAreaFractionAreRefused) {
  ScratchDir d("sig-denormal");
  const std::string scene = scene_file(d, kTiny);
  for (const std::string set : {"system.q=4.9e-324", "system.q=1e-310",
                                "system.area_fraction=4.9e-324", "system.area_fraction=1e-310"}) {
    SCOPED_TRACE(set);
    const auto r = run_quick(d, {"run", scene, "--quiet", "--out", "out", "--set", set}, 10);
    EXPECT_EQ(r.code, 2) << describe(r);
    EXPECT_TRUE(one_line(r.err)) << r.err;
    EXPECT_NE(r.err.find(set.substr(0, set.find('='))), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("allowed 1e-06 <= "), std::string::npos) << r.err;
    EXPECT_FALSE(fs::exists(d / "out"));
  }
}

// observe.bins = 100000 (the allowed maximum): the fits and the bootstrap take minutes.
TEST(Signals, SigtermStopsTheFits) {
  ScratchDir d("sig-fits");
  const std::string scene = scene_file(d, kTiny);
  expect_prompt_stop(d,
                     {"run", scene, "--quiet", "--out", "out", "--set", "observe.bins=100000",
                      "--set", "observe.bootstrap=200"},
                     3.0);
}

// `paper` stopped between or inside its points: exit 4 (interrupted, not a failure), the
// reason on stderr, and no paper.json (the study's completion marker).
TEST(Signals, SigtermStopsThePaperAsAnInterruption) {
  ScratchDir d("sig-paper");
  Child c({"paper", "--quick", "--quiet", "--threads", "2", "--out", "out"}, d.str());
  std::this_thread::sleep_for(std::chrono::milliseconds(2500));
  int st = 0;
  ASSERT_EQ(waitpid(c.pid(), &st, WNOHANG), 0) << "finished before the signal: " << c.err();
  c.signal_it(SIGTERM);
  EXPECT_EQ(c.wait(10.0), 4) << c.err();
  EXPECT_NE(c.err().find("interrupted"), std::string::npos) << c.err();
  EXPECT_FALSE(fs::exists(d / "out/paper.json"));
}

// A signal during the report (here a gnuplot that takes 3 s for a figure): exit 4 once the
// report step in progress ends, and no summary.json over a report it may have cut short;
// replicas.bin stays, from which `roughgas report` finishes the folder.
TEST(Signals, SigtermDuringTheReportLeavesNoCompletionMarker) {
  ScratchDir d("sig-report");
  const std::string scene = scene_file(d, kTiny);
  fs::create_directories(d / "bin");
  // It marks that the report has begun (a fixed wait after replicas.bin raced the analysis).
  write_text(
      d / "bin/gnuplot",
      "#!/bin/sh\n"
      "case \"$1\" in --version) echo 'gnuplot 5.4 patchlevel 2'; exit 0;; -e) exit 0;; esac\n"
      ": > '" +
          d / "in-gnuplot" + "'\n/bin/sleep 3\nexit 1\n");
  fs::permissions(d / "bin/gnuplot", fs::perms::owner_all);
  Child c({"run", scene, "--quiet", "--out", "out"}, d.str(), -1, d / "bin");
  // The simulation of kTiny takes a few hundred ms; then the report waits on gnuplot.
  for (int i = 0; i < 600 && !fs::exists(d / "in-gnuplot"); ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  ASSERT_TRUE(fs::exists(d / "in-gnuplot")) << c.err();
  c.signal_it(SIGTERM);
  EXPECT_EQ(c.wait(15.0), 4) << c.err();
  EXPECT_NE(c.err().find("interrupted during the report"), std::string::npos) << c.err();
  EXPECT_FALSE(fs::exists(d / "out/summary.json"));
  EXPECT_TRUE(fs::exists(d / "out/replicas.bin"));
}

// A FIFO as the scene blocked in open() (SIGINT restarts it): refused before opening.
TEST(Signals, FifoSceneIsRefused) {
  ScratchDir d("sig-fifo");
  const std::string fifo = d / "fifo.toml";
  ASSERT_EQ(mkfifo(fifo.c_str(), 0600), 0);
  const auto r = run_quick(d, {"run", fifo, "--quiet", "--out", "out"}, 5);
  EXPECT_EQ(r.code, 2) << describe(r);
  EXPECT_TRUE(one_line(r.err)) << r.err;
  EXPECT_NE(r.err.find("not a regular file"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(d / "out"));
  // A symlink to a regular scene file still works (theory: no simulation).
  const std::string real = scene_file(d, kTiny);
  fs::create_symlink(real, d / "link.toml");
  const auto t = run_quick(d, {"theory", d / "link.toml"}, 20);
  EXPECT_EQ(t.code, 0) << describe(t);
}

}  // namespace
}  // namespace roughgas::testing
