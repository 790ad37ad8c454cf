#pragma once
// Runs the real executable with stdout and stderr kept apart, a wall-clock limit (the process
// group is killed when it is exceeded: a hang fails the test instead of stalling the suite),
// and a scan of JSON results for NaN (nlohmann writes NaN and infinity as null).
#include <fcntl.h>
#include <signal.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cctype>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <nlohmann/json.hpp>
#include <string>
#include <thread>
#include <vector>

namespace roughgas::testing {

struct ExeResult {
  int code = -1;           // exit code; -1 when killed by a signal or the time limit
  int signal = 0;          // the signal that ended it, if any
  bool timed_out = false;  // killed because it ran longer than ExeOptions::timeout_s
  double seconds = 0;      // wall time
  std::string out, err;    // stdout, stderr
};

// The executable under test: ROUGHGAS_EXE (the build's), or the environment variable
// ROUGHGAS_EXE_OVERRIDE when set (e.g. an older build, to see which tests it fails).
inline const char* exe_path() {
  const char* o = std::getenv("ROUGHGAS_EXE_OVERRIDE");
  return o && *o ? o : ROUGHGAS_EXE;
}

struct ExeOptions {
  double timeout_s = 600;
  // >= 0: RLIMIT_FSIZE of the child in bytes, with SIGXFSZ ignored, so a write beyond it fails
  // with EFBIG as on a full disk.
  long long file_size_limit = -1;
  // The figures (gnuplot, ~1.5 s a run) are not what these tests check: without it on PATH
  // the executable writes the .gp scripts and notes that gnuplot is missing.
  bool figures = false;
  std::string cwd;  // working directory of the child; empty: the test's own
};

namespace detail {
inline std::string read_all(int fd) {
  std::string s;
  lseek(fd, 0, SEEK_SET);
  char buf[65536];
  for (ssize_t n; (n = read(fd, buf, sizeof buf)) > 0;) s.append(buf, static_cast<std::size_t>(n));
  return s;
}
inline int temp_fd() {
  char name[] = "/tmp/roughgas-exe-XXXXXX";
  const int fd = mkstemp(name);
  if (fd >= 0) unlink(name);
  return fd;
}
}  // namespace detail

inline ExeResult run_exe(const std::vector<std::string>& args, const ExeOptions& opt = {}) {
  ExeResult r;
  const int fo = detail::temp_fd(), fe = detail::temp_fd();
  if (fo < 0 || fe < 0) return r;
  const auto t0 = std::chrono::steady_clock::now();
  const pid_t pid = fork();
  if (pid < 0) return r;
  if (pid == 0) {
    setpgid(0, 0);
    dup2(fo, 1);
    dup2(fe, 2);
    const int nul = open("/dev/null", O_RDONLY);
    if (nul >= 0) dup2(nul, 0);
    if (!opt.cwd.empty() && chdir(opt.cwd.c_str()) != 0) _exit(126);
    if (!opt.figures) setenv("PATH", "/nonexistent-roughgas-test-path", 1);
    if (opt.file_size_limit >= 0) {
      signal(SIGXFSZ, SIG_IGN);
      const rlimit lim{static_cast<rlim_t>(opt.file_size_limit),
                       static_cast<rlim_t>(opt.file_size_limit)};
      setrlimit(RLIMIT_FSIZE, &lim);
    }
    std::vector<char*> argv;
    argv.push_back(const_cast<char*>(exe_path()));
    for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    execv(exe_path(), argv.data());
    _exit(127);
  }
  setpgid(pid, pid);  // also here: no race with the child's own call
  int st = 0;
  for (;;) {
    const pid_t w = waitpid(pid, &st, WNOHANG);
    if (w == pid) break;
    const double el = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    if (el > opt.timeout_s) {
      kill(-pid, SIGKILL);  // the group of the child started above, nothing else
      waitpid(pid, &st, 0);
      r.timed_out = true;
      break;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (WIFEXITED(st)) r.code = WEXITSTATUS(st);
  if (WIFSIGNALED(st)) r.signal = WTERMSIG(st);
  r.out = detail::read_all(fo);
  r.err = detail::read_all(fe);
  close(fo);
  close(fe);
  return r;
}

// Paths of every null, non-finite number and "nan"/"inf"/"non-finite" word in a JSON tree.
inline void find_non_finite(const nlohmann::json& j, const std::string& path,
                            std::vector<std::string>& bad) {
  if (j.is_null()) {
    bad.push_back(path + " = null");
  } else if (j.is_number_float()) {
    if (!std::isfinite(j.get<double>())) bad.push_back(path + " = " + j.dump());
  } else if (j.is_string()) {
    std::string s = j.get<std::string>();
    for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    for (const std::string word : {"nan", "inf", "infinity", "non-finite"}) {
      for (std::size_t p = s.find(word); p != std::string::npos; p = s.find(word, p + 1)) {
        const auto alnum = [&](std::size_t i) {
          return std::isalnum(static_cast<unsigned char>(s[i])) != 0;
        };
        const bool left = p == 0 || !alnum(p - 1);
        const bool right = p + word.size() >= s.size() || !alnum(p + word.size());
        if (left && right) bad.push_back(path + " = " + j.dump());
      }
    }
  } else if (j.is_object()) {
    for (auto it = j.begin(); it != j.end(); ++it) find_non_finite(*it, path + "/" + it.key(), bad);
  } else if (j.is_array()) {
    for (std::size_t i = 0; i < j.size(); ++i)
      find_non_finite(j[i], path + "/" + std::to_string(i), bad);
  }
}

inline std::vector<std::string> non_finite(const nlohmann::json& j) {
  std::vector<std::string> bad;
  find_non_finite(j, "", bad);
  return bad;
}

}  // namespace roughgas::testing
