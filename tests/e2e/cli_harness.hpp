#pragma once
// Runs the real executable for end-to-end tests: exit code, stdout+stderr, scratch folders.
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <random>
#include <sstream>
#include <string>
#include <thread>

namespace roughgas::testing {

struct Result {
  int code = -1;
  std::string output;
};

// Runs a shell command line; stdout and stderr together.
inline Result run_shell(const std::string& cmd) {
  Result r;
  FILE* p = popen((cmd + " 2>&1").c_str(), "r");
  if (!p) return r;
  char buf[4096];
  while (std::size_t n = fread(buf, 1, sizeof buf, p)) r.output.append(buf, n);
  const int st = pclose(p);
  r.code = WIFEXITED(st) ? WEXITSTATUS(st) : -1;
  return r;
}

inline Result run_cli(const std::string& args) {
  return run_shell(std::string(ROUGHGAS_EXE) + " " + args);
}

// A fresh empty folder under the system temp dir, removed at the end of the test.
class ScratchDir {
 public:
  explicit ScratchDir(const std::string& tag) {
    std::random_device rd;
    path_ = std::filesystem::temp_directory_path() /
            ("roughgas-" + tag + "-" + std::to_string(rd()) + std::to_string(getpid()));
    std::filesystem::create_directories(path_);
  }
  ~ScratchDir() {
    std::error_code ec;
    std::filesystem::remove_all(path_, ec);
  }
  std::string operator/(const std::string& name) const { return (path_ / name).string(); }
  std::string str() const { return path_.string(); }

 private:
  std::filesystem::path path_;
};

inline void write_text(const std::string& path, const std::string& text) {
  std::ofstream(path) << text;
}

// Writes a scene as d/scene.toml and returns its path.
inline std::string scene_file(const ScratchDir& d, const std::string& text) {
  write_text(d / "scene.toml", text);
  return d / "scene.toml";
}

inline std::string read_text(const std::string& path) {
  std::ifstream f(path);
  std::stringstream s;
  s << f.rdbuf();
  return s.str();
}

// Small but real: 256 rough disks driven by spin kicks, 6 replicas (ensemble and MPI tests).
inline const char* kSmallScene = R"(
[system]
N = 256
area_fraction = 0.34
[collision]
r = 0.5
r_t = 1.0
[driving.rotational]
f_dr = 20.0
T_dr = 1.0
[run]
replicas = 6
seed = 7
equilibrate = 50
sample = 200
samples = 40
[observe]
bins = 60
bootstrap = BOOTSTRAP
)";

// kSmallScene with the given bootstrap resamples, written to DIR/scene.toml.
inline std::string small_scene_text(int bootstrap) {
  std::string t = kSmallScene;
  t.replace(t.find("BOOTSTRAP"), 9, std::to_string(bootstrap));
  return t;
}

// summary.json without the fields that measure time (they differ from run to run).
inline nlohmann::json summary_without_timing(const std::string& dir) {
  auto j = nlohmann::json::parse(read_text(dir + "/summary.json"));
  j.erase("cost");
  return j;
}

}  // namespace roughgas::testing
