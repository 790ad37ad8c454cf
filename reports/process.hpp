#pragma once
// The external tools of the reports (gnuplot, pandoc), started without a shell: argv as
// given, so no file name or text of a folder is ever parsed as a command line. The child
// starts with SIGINT and SIGTERM at their defaults (std::system ignored SIGINT in the
// caller, so a Ctrl-C was lost); while it runs the caller watches the stop flag set by
// roughgas's signal handler, and on a signal ends the child and throws ToolInterrupted.
#include <atomic>
#include <stdexcept>
#include <string>
#include <vector>

namespace roughgas::reports {

// A signal arrived while a tool ran: the tool was ended, its output discarded.
struct ToolInterrupted : std::runtime_error {
  using std::runtime_error::runtime_error;
};

struct ToolCall {
  std::vector<std::string> argv;  // argv[0] is looked up on PATH
  std::string cwd;                // empty: the caller's
  // Files for the child's stdout and stderr (created or truncated); empty: /dev/null.
  // stderr_path == stdout_path: both into one file.
  std::string stdout_path, stderr_path;
  bool capture_stdout = false;  // stdout into ToolOutcome::out instead (at most 64 KiB kept)
};

struct ToolOutcome {
  int status = -1;  // exit status; -1 when it could not start or was ended by a signal
  std::string out;  // captured stdout
};

// The flag run_tool watches (app/ installs its signal handler's). Null: none.
void set_tool_interrupt(const std::atomic<bool>* flag);
// Whether that flag is set: the reports' own long loops (trajectory writing) poll it.
bool tool_interrupt_requested();

// Runs the tool to its end. Throws ToolInterrupted when the flag is set while it runs (the
// child gets SIGTERM, then SIGKILL after 2 s).
ToolOutcome run_tool(const ToolCall& call);

}  // namespace roughgas::reports
