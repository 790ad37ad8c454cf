#pragma once
// The subcommands of `roughgas`. Each returns the process exit code; bad input throws
// InputError (exit 2, nothing written), failures inside a run return 3.
#include "app/cli.hpp"

namespace roughgas::app {

inline constexpr int kExitOk = 0;
inline constexpr int kExitInput = 2;
inline constexpr int kExitFailure = 3;
inline constexpr int kExitInterrupted = 4;  // a checkpoint was written; --resume continues

int run_command(const CommandLine& cl);
int sweep_command(const CommandLine& cl);
int theory_command(const CommandLine& cl);
int merge_command(const CommandLine& cl);
int report_command(const CommandLine& cl);

}  // namespace roughgas::app
