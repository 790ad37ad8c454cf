// initial.configuration names a file that is untrusted input: each hostile file is refused
// before anything runs, one line naming the key and the problem, exit 2, no folder written.
#include <gtest/gtest.h>
#include <sys/stat.h>

#include <filesystem>
#include <fstream>
#include <string>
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

// kTiny (N = 64, area fraction 0.34) started from FILE.
std::string from(const std::string& file) {
  return kTiny + "[initial]\nconfiguration = \"" + file + "\"\n";
}

// A run's snapshot.xyz starts a new run (relative to the scene file's folder), whose
// scene.toml names the file by its absolute path.
TEST(InitialConfigurationFile, SnapshotOfARunStartsTheNextRun) {
  ScratchDir d("init_roundtrip");
  write_text(d / "scene.toml", kTiny + "particle_files = true\n");
  auto r = run_here(d, {"run", "scene.toml", "--quiet", "--out", "a"});
  ASSERT_EQ(r.code, 0) << describe(r);
  fs::create_directories(d / "next");
  write_text(d / "next/scene.toml", from("../a/snapshot.xyz"));
  r = run_here(d, {"run", "next/scene.toml", "--quiet", "--out", "b"});
  ASSERT_EQ(r.code, 0) << describe(r);
  EXPECT_NE(read_text(d / "b/scene.toml").find(d / "a/snapshot.xyz"), std::string::npos);
}

TEST(InitialConfigurationFile, HostileFilesAreRefusedBeforeAnythingRuns) {
  ScratchDir d("init_hostile");
  write_text(d / "scene.toml", kTiny + "particle_files = true\n");
  auto r = run_here(d, {"run", "scene.toml", "--quiet", "--out", "a"});
  ASSERT_EQ(r.code, 0) << describe(r);
  const std::string good = read_text(d / "a/snapshot.xyz");
  // Line k (0-based) of the good file, and the file with that line replaced.
  const auto lines = [&] {
    std::vector<std::string> v;
    std::size_t b = 0;
    for (std::size_t e; (e = good.find('\n', b)) != std::string::npos; b = e + 1)
      v.push_back(good.substr(b, e - b));
    return v;
  }();
  const auto join = [](const std::vector<std::string>& v) {
    std::string s;
    for (const auto& l : v) s += l + "\n";
    return s;
  };
  struct Case {
    std::string name, file, expect;
  };
  std::vector<Case> cases;
  {
    auto v = lines;
    v[5] = "D nan" + v[5].substr(v[5].find(' ', 2));  // x of disk 3
    cases.push_back({"nan", join(v), "not a finite number"});
  }
  {
    auto v = lines;
    v[3] = v[2];  // disk 1 on disk 0
    cases.push_back({"overlap", join(v), "disks 0 and 1"});
  }
  {
    auto v = lines;
    v[0] = "63";
    v.pop_back();
    cases.push_back({"wrong_n", join(v), "system.N = 64"});
  }
  {
    auto v = lines;
    v[1] = "Lattice=\"30 0 0 0 30 0 0 0 2\"" + v[1].substr(v[1].find("\" ") + 1);
    cases.push_back({"box", join(v), "box side"});
  }
  cases.push_back({"huge", good + std::string(200000, '#'), "larger than"});
  cases.push_back({"truncated", good.substr(0, good.size() / 2), ""});
  for (const auto& c : cases) write_text(d / (c.name + ".xyz"), c.file);
  mkfifo((d / "fifo.xyz").c_str(), 0600);
  cases.push_back({"fifo", "", "FIFO"});
  cases.push_back({"missing", "", "No such file"});
  for (const auto& c : cases) {
    SCOPED_TRACE(c.name);
    write_text(d / "bad.toml", from(c.name + ".xyz"));
    r = run_here(d, {"run", "bad.toml", "--quiet", "--out", "out_" + c.name});
    EXPECT_EQ(r.code, 2) << describe(r);
    EXPECT_TRUE(one_line(r.err)) << r.err;
    EXPECT_NE(r.err.find("initial.configuration"), std::string::npos) << r.err;
    EXPECT_NE(r.err.find(c.expect), std::string::npos) << r.err;
    EXPECT_FALSE(fs::exists(d / ("out_" + c.name)));
  }
  // 3D: refused with the error of every 2D-only key.
  write_text(d / "sph.toml",
             "[system]\ndimension = 3\nN = 64\nvolume_fraction = 0.2\n[collision]\nr = 0.5\nr_t = "
             "1.0\n[initial]\n"
             "configuration = \"a/snapshot.xyz\"\n");
  r = run_here(d, {"run", "sph.toml", "--quiet", "--out", "out_3d"});
  EXPECT_EQ(r.code, 2) << describe(r);
  EXPECT_NE(r.err.find("initial.configuration is not available in 3D yet"), std::string::npos)
      << r.err;
}

}  // namespace
}  // namespace roughgas::testing
