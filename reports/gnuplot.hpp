#pragma once
// Figures: a gnuplot script beside its CSV data, rendered to SVG and PNG by the gnuplot
// executable. A missing or failing gnuplot never fails a run: the script and data stay, and
// the figure records why there is no image (the report says so).
#include <string>

namespace roughgas::reports {

struct Figure {
  std::string name;     // file stem: NAME.gp, NAME.svg, NAME.png
  std::string caption;  // one sentence for the report
  std::string csv;      // the data file the script reads (beside it)
  bool svg = false, png = false;
  std::string note;  // why an image is missing (empty when both exist)
};

// Writes DIR/NAME.gp, whose `body` (plot commands reading files in DIR) is rendered once to
// NAME.svg and once to NAME.png, then runs gnuplot in DIR and checks its exit status and the
// images. width/height in pixels. svg = false: the PNG only (a figure whose SVG would be
// large).
Figure render_figure(const std::string& dir, const std::string& name, const std::string& caption,
                     const std::string& csv, const std::string& body, int width = 800,
                     int height = 560, bool svg = true);

// "gnuplot 5.4 patchlevel 4", or empty when gnuplot cannot be run.
std::string gnuplot_version();
// "pandoc 2.17.1.1", or empty when pandoc cannot be run.
std::string pandoc_version();
// Asks for gnuplot, its PNG terminal and pandoc at once (three processes side by side instead
// of one after another; each answer is kept for the process). Reports call it first.
void probe_tools();
// probe_tools() on a background thread, returning at once: a run calls it before simulating,
// so that the report finds the answers there (probe_tools() then waits for it, if at all).
void start_probing_tools();

// Quotes s for a POSIX shell command line.
std::string shell_quote(const std::string& s);
// Runs a shell command, returns its exit status (-1 when it could not run or was signalled).
int run_shell(const std::string& command);
// First line of a command's stdout ("" when it fails).
std::string first_output_line(const std::string& command);

// A string as a gnuplot single-quoted literal.
std::string gp_quote(const std::string& s);

}  // namespace roughgas::reports
