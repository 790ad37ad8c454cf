#include <gsl/gsl_errno.h>

#include <cstdio>
#include <exception>
#include <iostream>

#include "app/cli.hpp"
#include "app/commands.hpp"
#include "app/cost.hpp"
#include "app/input_error.hpp"
#include "app/paper.hpp"

int main(int argc, char** argv) {
  using namespace roughgas::app;
  // GSL's default handler aborts the process; every status is checked instead.
  gsl_set_error_handler_off();
  try {
    const CommandLine cl = parse_command_line(argc, argv);
    if (!cl.help_text.empty()) {
      std::cout << cl.help_text;
      return kExitOk;
    }
    install_signal_handlers();
    if (cl.command == "run") return run_command(cl);
    if (cl.command == "sweep") return sweep_command(cl);
    if (cl.command == "theory") return theory_command(cl);
    if (cl.command == "merge") return merge_command(cl);
    if (cl.command == "report") return report_command(cl);
    if (cl.command == "cost") return cost_command(cl);
    if (cl.command == "paper") return paper_command(cl);
    throw InputError("command '" + cl.command + "' is not available in this build");
  } catch (const InputError& e) {
    std::fprintf(stderr, "roughgas: %s\n", e.what());
    return kExitInput;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "roughgas: error: %s\n", InputError::one_line(e.what()).c_str());
    return kExitFailure;
  }
}
