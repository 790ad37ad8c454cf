// A run that cannot fit in memory is refused before anything is allocated
// (exit 2, one line naming N, the bytes needed and the bytes available), not a bare
// "failed: std::bad_alloc" per replica. Fails on the executable before the fix
// (ROUGHGAS_EXE_OVERRIDE=old: exit 3 after every replica fails).
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <string>
#include <vector>

#include "tests/faults/fault_harness.hpp"

namespace roughgas::testing {
namespace {

namespace fs = std::filesystem;

void expect_refused(const ExeResult& r, const std::string& n) {
  EXPECT_EQ(r.code, 2) << "exit " << r.code << (r.timed_out ? " (timed out)" : "")
                       << "\nstderr: " << r.err;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  EXPECT_NE(r.err.find("system.N = " + n), std::string::npos) << r.err;
  EXPECT_NE(r.err.find(" bytes ("), std::string::npos) << r.err;  // needed, and available
  EXPECT_NE(r.err.find("available"), std::string::npos) << r.err;
  EXPECT_EQ(r.err.find("bad_alloc"), std::string::npos) << r.err;
}

TEST(Memory, BillionDisksAreRefusedNamingTheBytes) {
  ScratchDir d("mem-billion");
  const std::string scene = scene_file(d, kTiny);
  ExeOptions o;
  o.cwd = d.str();
  o.timeout_s = 60;
  const auto r =
      run_exe({"run", scene, "--quiet", "--out", "out", "--set", "system.N=1000000000"}, o);
  expect_refused(r, "1000000000");
  EXPECT_FALSE(fs::exists(d / "out"));
}

// Under an address-space limit (ulimit -v 1 GiB) 10^7 disks (~3 GiB a replica) cannot fit:
// the limit is what the message names.
TEST(Memory, AnAddressSpaceLimitIsHonoured) {
  ScratchDir d("mem-rlimit");
  const std::string scene = scene_file(d, kTiny);
  const std::string cmd = "cd '" + d.str() + "' && ulimit -v 1048576 && exec timeout -s KILL 15 '" +
                          std::string(exe_path()) + "' run '" + scene +
                          "' --quiet --out out --threads 1 --set system.N=10000000";
  const Result sh = run_shell("sh -c \"" + cmd + "\"");
  ExeResult r;
  r.code = sh.code;
  r.err = sh.output;  // --quiet: only stderr
  expect_refused(r, "10000000");
  EXPECT_NE(r.err.find("RLIMIT_AS"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(d / "out"));
}

}  // namespace
}  // namespace roughgas::testing
