// Bounded before running, and stopped while writing: every output counts in the memory
// estimate, a trajectory being written stops on a signal, a run of days says so before it
// starts, and the area-fraction range is one the lattice start prepares at that N. Each
// test fails on the executable before the fix (ROUGHGAS_EXE_OVERRIDE=old).
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <chrono>
#include <filesystem>
#include <string>
#include <thread>
#include <vector>

#include "tests/faults/fault_harness.hpp"

namespace roughgas::testing {
namespace {

namespace fs = std::filesystem;

ExeResult run_in(const ScratchDir& d, const std::vector<std::string>& args, double limit_s) {
  ExeOptions o;
  o.cwd = d.str();
  o.timeout_s = limit_s;
  return run_exe(args, o);
}

// 10^5 frames of 20000 disks are ~48 GB a replica: refused up front naming the key and the
// bytes (under ulimit -v 4 GiB, so the executable before the fix ends in bad_alloc or is killed
// instead of filling the machine).
TEST(Memory, TrajectoryFramesCountInTheEstimate) {
  ScratchDir d("mem-trajectory");
  const std::string scene = scene_file(d, kTiny);
  const std::string cmd = "cd '" + d.str() + "' && ulimit -v 4194304 && exec timeout -s KILL 15 '" +
                          std::string(exe_path()) + "' run '" + scene +
                          "' --quiet --out out --threads 1 --set system.N=20000 --set "
                          "observe.trajectory.frames=100000 --set observe.trajectory.every=1e-9";
  const Result r = run_shell("sh -c \"" + cmd + " 2>&1\"");
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_TRUE(one_line(r.output)) << r.output;
  EXPECT_NE(r.output.find("observe.trajectory.frames = 100000"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find(" bytes ("), std::string::npos) << r.output;
  EXPECT_EQ(r.output.find("bad_alloc"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(d / "out"));
}

// 10^5 frames of 64 disks: ~400 MB of text. SIGTERM once the report has begun (replicas.csv
// is its first file; the trajectory follows): exit 4 within 2 s, no trajectory-0.xyz and no
// temporary of it, no summary.json.
TEST(Signals, SigtermStopsTrajectoryWriting) {
  ScratchDir d("sig-trajectory");
  const std::string scene = scene_file(d, kTiny);
  Child c({"run", scene, "--quiet", "--out", "out", "--threads", "1", "--set", "run.replicas=1",
           "--set", "run.sample=1000", "--set", "observe.trajectory.frames=100000", "--set",
           "observe.trajectory.every=0.005"},
          d.str());
  ASSERT_TRUE(wait_for_file(d / "out/replicas.csv", 60)) << c.err();
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  int st = 0;
  ASSERT_EQ(waitpid(c.pid(), &st, WNOHANG), 0) << "finished before the signal: " << c.err();
  const auto t0 = std::chrono::steady_clock::now();
  c.signal_it(SIGTERM);
  const int code = c.wait(10.0);
  const double took = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  EXPECT_EQ(code, 4) << "after " << took << " s\nstderr: " << c.err();
  EXPECT_LT(took, 2.0) << c.err();
  EXPECT_FALSE(fs::exists(d / "out/summary.json"));
  for (const auto& name : entries(d / "out"))
    EXPECT_EQ(name.find("trajectory"), std::string::npos) << name << " left behind";
}

// The documented maximum 0.85 is prepared at N = 256 and 100 (the run finishes), and at
// N = 128, where no lattice reaches it, the scene is refused at once naming the key, N and
// the fraction reachable there (it failed after seconds with "cannot place the disks").
TEST(Lattice, TheDocumentedMaximumAreaFractionIsPreparedOrRefusedAtOnce) {
  ScratchDir d("lattice-085");
  const std::string scene = scene_file(d, kTiny);
  for (const std::string n : {"256", "100", "141"}) {
    SCOPED_TRACE("N = " + n);
    const auto r =
        run_in(d,
               {"run", scene, "--quiet", "--out", "out-" + n, "--set", "system.area_fraction=0.85",
                "--set", "system.N=" + n, "--set", "run.equilibrate=1", "--set", "run.sample=2"},
               60);
    EXPECT_EQ(r.code, 0) << describe(r);
    EXPECT_TRUE(fs::exists(d / ("out-" + n + "/summary.json")));
  }
  for (const std::string n : {"128", "2"}) {
    SCOPED_TRACE("N = " + n);
    const auto r = run_in(d,
                          {"run", scene, "--quiet", "--out", "bad", "--set",
                           "system.area_fraction=0.85", "--set", "system.N=" + n},
                          10);
    EXPECT_EQ(r.code, 2) << describe(r);
    EXPECT_TRUE(one_line(r.err)) << r.err;
    EXPECT_NE(r.err.find("system.area_fraction = 0.85"), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("system.N = " + n), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("reaches at most 0."), std::string::npos) << r.err;
    EXPECT_LT(r.seconds, 5.0);
    EXPECT_FALSE(fs::exists(d / "bad"));
  }
}

// A dilute gas in a big box: at area_fraction 1e-6, N = 1000 the cell grid would have 5.5e8
// cells (gigabytes, minutes of page faults before the first event, deaf to signals meanwhile);
// refused at once naming the key and the area fraction this N allows. N = 1000 at 1e-4 runs.
TEST(Hangs, ACellGridOfGigabytesIsRefusedBeforeAnythingRuns) {
  ScratchDir d("dilute-grid");
  const std::string scene = scene_file(d, kTiny);
  const auto r = run_in(d,
                        {"run", scene, "--quiet", "--out", "bad", "--set",
                         "system.area_fraction=1e-6", "--set", "system.N=1000"},
                        20);
  EXPECT_EQ(r.code, 2) << describe(r);
  EXPECT_TRUE(one_line(r.err)) << r.err;
  EXPECT_NE(r.err.find("system.area_fraction = 1e-06"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("area_fraction >= "), std::string::npos) << r.err;
  EXPECT_LT(r.seconds, 5.0);
  EXPECT_FALSE(fs::exists(d / "bad"));
  const auto ok = run_in(d,
                         {"run", scene, "--quiet", "--out", "ok", "--set",
                          "system.area_fraction=1e-4", "--set", "system.N=1000", "--set",
                          "run.equilibrate=0.01", "--set", "run.sample=0.02", "--set",
                          "run.replicas=1"},
                         60);
  EXPECT_EQ(ok.code, 0) << describe(ok);
}

// run.sample = 1e9 at N = 1000 (~10^12 collisions): one warning line before anything runs,
// naming the key and the estimated time; SIGTERM still stops it (exit 4).
TEST(Hangs, ARunOfDaysIsAnnouncedWithItsKeyAndStillStops) {
  ScratchDir d("hang-eta");
  const std::string scene = scene_file(d, kTiny);
  Child c({"run", scene, "--quiet", "--out", "out", "--set", "system.N=1000", "--set",
           "run.sample=1e9"},
          d.str());
  std::string err;
  for (int i = 0; i < 100 && (err = c.err()).find('\n') == std::string::npos; ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  c.signal_it(SIGTERM);
  EXPECT_EQ(c.wait(10.0), 4) << c.err();
  const std::string first = err.substr(0, err.find('\n'));
  EXPECT_NE(first.find("roughgas: warning: "), std::string::npos) << err;
  EXPECT_NE(first.find("estimated to take"), std::string::npos) << err;
  EXPECT_NE(first.find("days"), std::string::npos) << err;
  EXPECT_NE(first.find("run.sample = 1e+09"), std::string::npos) << err;
  EXPECT_FALSE(fs::exists(d / "out/summary.json"));
}

}  // namespace
}  // namespace roughgas::testing
