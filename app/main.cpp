#include <gsl/gsl_errno.h>

#include <cstdio>
#include <exception>
#include <iostream>

#include "app/cli.hpp"
#include "app/commands.hpp"
#include "app/cost.hpp"
#include "app/paper.hpp"
#include "app/runner.hpp"
#include "reports/process.hpp"
#include "scene/input_error.hpp"
#ifdef ROUGHGAS_MPI
#include "ensemble/mpi/mpi_ensemble.hpp"
#endif

namespace {
// Under mpirun only rank 0 prints what every rank would print alike (help, bad input).
bool echo_rank() {
#ifdef ROUGHGAS_MPI
  return roughgas::mpi::world_rank() == 0;
#else
  return true;
#endif
}
}  // namespace

// What a command printed must have reached stdout (a full disk, /dev/full, a closed pipe):
// otherwise one line on stderr and exit 1.
static int finish_stdout(int rc) {
  std::cout.flush();
  if (std::cout) return rc;
  std::fprintf(stderr, "roughgas: error: cannot write to standard output\n");
  return roughgas::app::kExitFailure;
}

static int run_main(int argc, char** argv) {
  using namespace roughgas::app;
  // GSL's default handler aborts the process; every status is checked instead.
  gsl_set_error_handler_off();
  try {
    const CommandLine cl = parse_command_line(argc, argv);
    if (!cl.help_text.empty()) {
      if (echo_rank()) std::cout << cl.help_text;
      return finish_stdout(kExitOk);
    }
    install_signal_handlers();
#ifdef ROUGHGAS_MPI
    if (roughgas::mpi::world_size() > 1 && cl.command != "run" && cl.command != "sweep")
      throw InputError(cl.command + " runs in one process: start it without mpirun (only run " +
                       "and sweep distribute over MPI ranks)");
#endif
    int rc = -1;
    if (cl.command == "run") rc = run_command(cl);
    if (cl.command == "sweep") rc = sweep_command(cl);
    if (cl.command == "theory") rc = theory_command(cl);
    if (cl.command == "merge") rc = merge_command(cl);
    if (cl.command == "report") rc = report_command(cl);
    if (cl.command == "cost") rc = cost_command(cl);
    if (cl.command == "paper") rc = paper_command(cl);
    if (rc < 0) throw InputError("command '" + cl.command + "' is not available in this build");
    return finish_stdout(rc);
  } catch (const Interrupted& e) {
    std::fprintf(stderr, "roughgas: %s\n", e.what());
    return kExitInterrupted;
  } catch (const roughgas::reports::ToolInterrupted& e) {
    // gnuplot or pandoc ended by the signal in any phase's report: an interruption (exit 4);
    // the completion marker, written last, was not reached.
    std::fprintf(stderr, "roughgas: %s\n", e.what());
    return kExitInterrupted;
  } catch (const InputError& e) {
    if (echo_rank()) std::fprintf(stderr, "roughgas: %s\n", e.what());
    return kExitInput;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "roughgas: error: %s\n", InputError::one_line(e.what()).c_str());
    return kExitFailure;
  }
}

int main(int argc, char** argv) {
#ifdef ROUGHGAS_MPI
  // MPI_Init_thread here, MPI_Finalize (or MPI_Abort after a failure) in finish().
  roughgas::mpi::Session mpi(argc, argv);
  return mpi.finish(run_main(argc, argv));
#else
  return run_main(argc, argv);
#endif
}
