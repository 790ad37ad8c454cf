#pragma once
// Figures: a gnuplot script beside its CSV data, rendered to SVG and PNG by the gnuplot
// executable. A missing or failing gnuplot never fails a run: the script and data stay, and
// the figure records why there is no image (the report says so).
#include <string>
#include <vector>

#include "reports/escape.hpp"
#include "reports/process.hpp"

namespace roughgas::reports {

struct Figure {
  std::string name;     // file stem: NAME.gp, NAME.svg, NAME.png
  std::string caption;  // one sentence for the report
  std::string csv;      // the data file the script reads (beside it)
  bool svg = false, png = false;
  std::string note;  // why an image is missing (empty when both exist)
  // gnuplot ran but left no complete image (full disk, crash): the previous image, if any,
  // was kept, and the caller must not call the figure rebuilt. (A missing gnuplot is no
  // failure: the script is the figure's rebuild recipe.)
  bool failed = false;
};

// Names of the figures that failed (Figure::failed) since the last call, which clears them:
// `report` exits non-zero when any did, `run` warns.
std::vector<std::string> take_figure_failures();
// A complete image: a PNG from its signature to its IEND chunk, an SVG ending in </svg>.
bool complete_png(const std::string& path);
bool complete_svg(const std::string& path);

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

// First line of a tool's stdout ("" when it cannot run or fails); argv without a shell.
std::string first_output_line(const std::vector<std::string>& argv);

}  // namespace roughgas::reports
