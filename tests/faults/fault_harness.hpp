#pragma once
// Helpers of the fault suite: a child roughgas that runs in the background (to be
// signalled or raced), small scenes, and the order in which files land in a folder (inotify).
#include <fcntl.h>
#include <signal.h>
#include <sys/inotify.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <string>
#include <thread>
#include <vector>

#include "tests/e2e/cli_harness.hpp"
#include "tests/e2e/hard/run_exe.hpp"

namespace roughgas::testing {

// A child's outcome for a failure message: exit code, time-out or signal, stderr and stdout.
inline std::string describe(const ExeResult& r) {
  return "exit " + std::to_string(r.code) + (r.timed_out ? " (timed out)" : "") +
         (r.signal ? " (signal " + std::to_string(r.signal) + ")" : "") + "\nstderr: " + r.err +
         "\nstdout: " + r.out;
}

// Exactly one line, newline-terminated: how every refusal is said.
inline bool one_line(const std::string& s) {
  return !s.empty() && s.back() == '\n' && std::count(s.begin(), s.end(), '\n') == 1;
}

// A few hundred milliseconds: 64 rough disks, 2 replicas.
inline const std::string kTiny =
    "[system]\nN = 64\narea_fraction = 0.34\n"
    "[collision]\nr = 0.5\nr_t = 1.0\n"
    "[driving.rotational]\nf_dr = 20.0\nT_dr = 1.0\n"
    "[run]\nreplicas = 2\nequilibrate = 5\nsample = 10\nsamples = 8\n"
    "[observe]\nbootstrap = 0\n";

// Runs for hours unless stopped.
inline std::string long_scene() {
  std::string s = kTiny;
  s.replace(s.find("sample = 10"), 11, "sample = 1e8");
  return s;
}

// A roughgas started in the background, in its own process group; killed at destruction.
class Child {
 public:
  // path: the child's PATH (default: none, so no gnuplot or pandoc is found).
  Child(const std::vector<std::string>& args, const std::string& cwd,
        long long file_size_limit = -1,
        const std::string& path = "/nonexistent-roughgas-test-path") {
    pid_ = fork();
    if (pid_ == 0) {
      setpgid(0, 0);
      if (chdir(cwd.c_str()) != 0) _exit(126);
      const int nul = open("/dev/null", O_RDWR);
      if (nul >= 0) dup2(nul, 0), dup2(nul, 1);
      err_ = cwd + "/.child-stderr";
      const int fe = open(err_.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
      if (fe >= 0) dup2(fe, 2);
      setenv("PATH", path.c_str(), 1);
      if (file_size_limit >= 0) {
        signal(SIGXFSZ, SIG_IGN);
        const rlimit lim{static_cast<rlim_t>(file_size_limit),
                         static_cast<rlim_t>(file_size_limit)};
        setrlimit(RLIMIT_FSIZE, &lim);
      }
      std::vector<char*> argv{const_cast<char*>(exe_path())};
      for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
      argv.push_back(nullptr);
      execv(exe_path(), argv.data());
      _exit(127);
    }
    setpgid(pid_, pid_);
    err_ = cwd + "/.child-stderr";
  }
  ~Child() {
    if (pid_ > 0 && !done_) {
      kill(-pid_, SIGKILL);
      int st = 0;
      waitpid(pid_, &st, 0);
    }
  }
  pid_t pid() const { return pid_; }
  void signal_it(int sig) { kill(pid_, sig); }
  // Exit code, or -1 (signalled or still running after timeout_s: then killed).
  int wait(double timeout_s) {
    const auto t0 = std::chrono::steady_clock::now();
    int st = 0;
    for (;;) {
      if (waitpid(pid_, &st, WNOHANG) == pid_) break;
      if (std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() >
          timeout_s) {
        kill(-pid_, SIGKILL);
        waitpid(pid_, &st, 0);
        done_ = true;
        return -1;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
    done_ = true;
    return WIFEXITED(st) ? WEXITSTATUS(st) : -1;
  }
  std::string err() const { return read_text(err_); }

 private:
  pid_t pid_ = -1;
  bool done_ = false;
  std::string err_;
};

// Records the files closed after writing or renamed into `dir` (not its subfolders), in order.
class LandingOrder {
 public:
  explicit LandingOrder(const std::string& dir) {
    fd_ = inotify_init1(IN_NONBLOCK | IN_CLOEXEC);
    if (fd_ >= 0) inotify_add_watch(fd_, dir.c_str(), IN_CLOSE_WRITE | IN_MOVED_TO);
  }
  ~LandingOrder() {
    if (fd_ >= 0) close(fd_);
  }
  bool ok() const { return fd_ >= 0; }
  // Every name so far, temporaries (hidden names, "*.tmp") left out.
  std::vector<std::string> names() {
    alignas(inotify_event) char buf[1 << 16];
    for (ssize_t n; (n = read(fd_, buf, sizeof buf)) > 0;) {
      for (char* p = buf; p < buf + n;) {
        const auto* e = reinterpret_cast<const inotify_event*>(p);
        const std::string name = e->len ? e->name : "";
        const bool tmp = name.empty() || name[0] == '.' ||
                         (name.size() > 4 && name.compare(name.size() - 4, 4, ".tmp") == 0);
        if (!tmp) names_.push_back(name);
        p += sizeof(inotify_event) + e->len;
      }
    }
    return names_;
  }

 private:
  int fd_ = -1;
  std::vector<std::string> names_;
};

// Splits a command line printed for a POSIX shell: words, '...' quoting, '\'' and \x.
inline std::vector<std::string> shell_split(const std::string& line) {
  std::vector<std::string> out;
  std::string w;
  bool in_word = false;
  for (std::size_t i = 0; i < line.size(); ++i) {
    const char c = line[i];
    if (c == '\'') {
      in_word = true;
      for (++i; i < line.size() && line[i] != '\''; ++i) w += line[i];
    } else if (c == '\\' && i + 1 < line.size()) {
      in_word = true;
      w += line[++i];
    } else if (c == ' ' || c == '\t' || c == '\n') {
      if (in_word) out.push_back(w), w.clear(), in_word = false;
    } else {
      in_word = true;
      w += c;
    }
  }
  if (in_word) out.push_back(w);
  return out;
}

inline std::vector<std::string> entries(const std::string& dir) {
  std::vector<std::string> v;
  std::error_code ec;
  for (const auto& e : std::filesystem::directory_iterator(dir, ec))
    v.push_back(e.path().filename().string());
  return v;
}

// Waits until `path` exists (and is non-empty), at most timeout_s.
inline bool wait_for_file(const std::string& path, double timeout_s) {
  const auto t0 = std::chrono::steady_clock::now();
  while (std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() < timeout_s) {
    std::error_code ec;
    if (std::filesystem::exists(path, ec) && std::filesystem::file_size(path, ec) > 0) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  return false;
}

}  // namespace roughgas::testing
