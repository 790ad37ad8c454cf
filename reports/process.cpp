#include "reports/process.hpp"

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <thread>

extern char** environ;

namespace roughgas::reports {

namespace {

std::atomic<const std::atomic<bool>*> g_flag{nullptr};

bool stop_requested() {
  const auto* f = g_flag.load();
  return f && f->load();
}

struct Actions {
  posix_spawn_file_actions_t a;
  Actions() { posix_spawn_file_actions_init(&a); }
  ~Actions() { posix_spawn_file_actions_destroy(&a); }
};
struct Attributes {
  posix_spawnattr_t a;
  Attributes() { posix_spawnattr_init(&a); }
  ~Attributes() { posix_spawnattr_destroy(&a); }
};

// Ends the child: SIGTERM, SIGKILL when it is still there after 2 s; reaps it.
void end_child(pid_t pid) {
  kill(pid, SIGTERM);
  const auto t0 = std::chrono::steady_clock::now();
  int st = 0;
  while (waitpid(pid, &st, WNOHANG) == 0) {
    if (std::chrono::steady_clock::now() - t0 > std::chrono::seconds(2)) {
      kill(pid, SIGKILL);
      waitpid(pid, &st, 0);
      return;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
}

}  // namespace

void set_tool_interrupt(const std::atomic<bool>* flag) {
  g_flag.store(flag);
}

bool tool_interrupt_requested() {
  return stop_requested();
}

ToolOutcome run_tool(const ToolCall& call) {
  ToolOutcome r;
  if (call.argv.empty()) return r;
  if (stop_requested()) throw ToolInterrupted("interrupted before " + call.argv[0] + " ran");
  Actions fa;
  Attributes at;
  int pipe_fd[2] = {-1, -1};
  if (call.capture_stdout && pipe2(pipe_fd, O_CLOEXEC) != 0) return r;
  const auto close_pipe = [&] {
    for (int& fd : pipe_fd)
      if (fd >= 0) close(fd), fd = -1;
  };
  const int out_flags = O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC | O_NOFOLLOW;
  posix_spawn_file_actions_addopen(&fa.a, 0, "/dev/null", O_RDONLY, 0);
  if (call.capture_stdout) {
    posix_spawn_file_actions_adddup2(&fa.a, pipe_fd[1], 1);
  } else if (call.stdout_path.empty()) {
    posix_spawn_file_actions_addopen(&fa.a, 1, "/dev/null", O_WRONLY, 0);
  } else {
    posix_spawn_file_actions_addopen(&fa.a, 1, call.stdout_path.c_str(), out_flags, 0644);
  }
  if (!call.stderr_path.empty() && call.stderr_path == call.stdout_path && !call.capture_stdout) {
    posix_spawn_file_actions_adddup2(&fa.a, 1, 2);
  } else if (call.stderr_path.empty()) {
    posix_spawn_file_actions_addopen(&fa.a, 2, "/dev/null", O_WRONLY, 0);
  } else {
    posix_spawn_file_actions_addopen(&fa.a, 2, call.stderr_path.c_str(), out_flags, 0644);
  }
  if (!call.cwd.empty()) posix_spawn_file_actions_addchdir_np(&fa.a, call.cwd.c_str());
  // The child starts with default SIGINT/SIGTERM/SIGPIPE and nothing blocked, whatever the
  // caller's dispositions.
  sigset_t def, none;
  sigemptyset(&def);
  sigaddset(&def, SIGINT);
  sigaddset(&def, SIGTERM);
  sigaddset(&def, SIGPIPE);
  sigaddset(&def, SIGXFSZ);
  sigemptyset(&none);
  posix_spawnattr_setsigdefault(&at.a, &def);
  posix_spawnattr_setsigmask(&at.a, &none);
  posix_spawnattr_setflags(&at.a, POSIX_SPAWN_SETSIGDEF | POSIX_SPAWN_SETSIGMASK);
  std::vector<char*> argv;
  for (const auto& a : call.argv) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  pid_t pid = -1;
  const int e = posix_spawnp(&pid, argv[0], &fa.a, &at.a, argv.data(), environ);
  if (pipe_fd[1] >= 0) close(pipe_fd[1]), pipe_fd[1] = -1;
  if (e != 0) {
    close_pipe();
    return r;
  }
  int st = 0;
  for (;;) {
    if (stop_requested()) {
      close_pipe();
      end_child(pid);
      throw ToolInterrupted("interrupted while " + call.argv[0] + " ran");
    }
    if (pipe_fd[0] >= 0) {
      pollfd p{pipe_fd[0], POLLIN, 0};
      if (poll(&p, 1, 20) > 0) {
        char buf[4096];
        const ssize_t n = read(pipe_fd[0], buf, sizeof buf);
        if (n > 0) {
          if (r.out.size() < (1u << 16)) r.out.append(buf, static_cast<std::size_t>(n));
          continue;
        }
        if (n == 0 || errno != EINTR) close(pipe_fd[0]), pipe_fd[0] = -1;
      }
      continue;
    }
    const pid_t w = waitpid(pid, &st, WNOHANG);
    if (w == pid) break;
    if (w < 0 && errno != EINTR) return r;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  close_pipe();
  // A Ctrl-C reaches the tool with the process group, so it may be gone before the flag is seen.
  if (stop_requested()) throw ToolInterrupted("interrupted while " + call.argv[0] + " ran");
  if (WIFEXITED(st)) r.status = WEXITSTATUS(st);
  return r;
}

}  // namespace roughgas::reports
