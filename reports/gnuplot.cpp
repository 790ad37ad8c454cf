#include "reports/gnuplot.hpp"

#include <sys/wait.h>

#include <algorithm>
#include <cctype>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <future>
#include <mutex>
#include <sstream>
#include <stdexcept>
#include <utility>

#include "serial/bytes.hpp"

namespace roughgas::reports {

namespace fs = std::filesystem;

std::string first_output_line(const std::vector<std::string>& argv) {
  ToolCall c;
  c.argv = argv;
  c.capture_stdout = true;
  const ToolOutcome r = run_tool(c);
  if (r.status != 0) return {};
  std::string line = r.out.substr(0, r.out.find('\n'));
  while (!line.empty() && line.back() == '\r') line.pop_back();
  return line;
}

std::string gnuplot_version() {
  static const std::string v = first_output_line({"gnuplot", "--version"});
  return v;
}

std::string pandoc_version() {
  static const std::string v = first_output_line({"pandoc", "--version"});
  return v;
}

namespace {

// pngcairo draws antialiased text; the libgd png terminal is the fallback.
const std::string& png_terminal() {
  static const std::string t = [] {
    ToolCall c;
    c.argv = {"gnuplot", "-e", "set terminal pngcairo"};
    return run_tool(c).status == 0 ? "pngcairo" : "png";
  }();
  return t;
}

std::mutex g_failures_mutex;
std::vector<std::string> g_failures;

// The last `n` bytes of a regular file (fewer when it is shorter), and its first `n`.
bool ends_and_starts(const std::string& path, std::string& head, std::string& tail, std::size_t n) {
  if (!is_regular_file(path)) return false;
  std::ifstream in(path, std::ios::binary);
  if (!in) return false;
  in.seekg(0, std::ios::end);
  const auto size = static_cast<std::size_t>(in.tellg());
  head.assign(std::min(n, size), '\0');
  tail.assign(std::min(n, size), '\0');
  in.seekg(0);
  in.read(head.data(), static_cast<std::streamsize>(head.size()));
  in.seekg(static_cast<std::streamoff>(size - tail.size()));
  in.read(tail.data(), static_cast<std::streamsize>(tail.size()));
  return static_cast<bool>(in);
}

}  // namespace

bool complete_png(const std::string& path) {
  static const std::string sig("\x89PNG\r\n\x1a\n", 8);
  // The IEND chunk: zero length, type, its fixed CRC.
  static const std::string iend("\0\0\0\0IEND\xae\x42\x60\x82", 12);
  std::string head, tail;
  return ends_and_starts(path, head, tail, 12) && head.size() == 12 &&
         head.compare(0, 8, sig) == 0 && tail == iend;
}

bool complete_svg(const std::string& path) {
  std::string head, tail;
  if (!ends_and_starts(path, head, tail, 64)) return false;
  while (!tail.empty() && std::isspace(static_cast<unsigned char>(tail.back()))) tail.pop_back();
  return tail.size() >= 6 && tail.compare(tail.size() - 6, 6, "</svg>") == 0;
}

std::vector<std::string> take_figure_failures() {
  std::lock_guard lock(g_failures_mutex);
  return std::exchange(g_failures, {});
}

void probe_tools() {
  auto g = std::async(std::launch::async, [] { return png_terminal(); });
  auto p = std::async(std::launch::async, [] { return pandoc_version(); });
  (void)gnuplot_version();
  g.get();
  p.get();
}

void start_probing_tools() {
  // Held until exit, whose destructor waits for the probes (a few tens of ms) if still running.
  static const auto probing = std::async(std::launch::async, probe_tools);
}

Figure render_figure(const std::string& dir, const std::string& name, const std::string& caption,
                     const std::string& csv, const std::string& body, int width, int height,
                     bool want_svg) {
  Figure f{name, caption, csv, false, false, ""};
  const bool have_gnuplot = !gnuplot_version().empty();
  const std::string png = have_gnuplot ? png_terminal() : "pngcairo";
  // The script as kept (it draws NAME.svg and NAME.png); the run draws into unique temporaries
  // instead, renamed into place once gnuplot has succeeded.
  const auto script = [&](const std::string& svg_out, const std::string& png_out) {
    std::ostringstream gp;
    gp << "# " << caption << "\n# Data: " << csv << ". Rebuild: gnuplot " << name << ".gp\n"
       << "set datafile separator ','\nset datafile commentschars '#'\n";
    if (want_svg)
      gp << "set terminal svg size " << width << "," << height
         << " dynamic enhanced font 'Helvetica,14' background '#ffffff'\n"
         << "set output " << gp_quote(svg_out) << "\n"
         << body << "\nunset multiplot\nset output\n";
    gp << "set terminal " << png << " size " << width << "," << height
       << " enhanced font 'Helvetica,11' background '#ffffff'\n"
       << "set output " << gp_quote(png_out) << "\n"
       << body << "\nunset multiplot\nset output\n";
    return gp.str();
  };
  write_text_atomic(dir + "/" + name + ".gp", script(name + ".svg", name + ".png"));
  if (!have_gnuplot) {
    f.note = "gnuplot not found: run `gnuplot " + name + ".gp` in " + dir + " to draw it";
    return f;
  }
  const fs::path d(dir);
  const auto leaf = [](const std::string& p) { return fs::path(p).filename().string(); };
  const std::string svg = dir + "/" + name + ".svg", pngf = dir + "/" + name + ".png";
  const std::string tsvg = make_temp_file(svg), tpng = make_temp_file(pngf);
  const std::string tgp = make_temp_file(dir + "/" + name + ".gp");
  const std::string tlog = make_temp_file(dir + "/" + name + ".log");
  std::string error;
  try {
    {
      std::ofstream out(tgp, std::ios::trunc);
      out << script(leaf(tsvg), leaf(tpng));
      if (!out.flush()) throw std::runtime_error("cannot write " + tgp);
    }
    ToolCall call;
    call.argv = {"gnuplot", leaf(tgp)};
    call.cwd = dir;
    call.stdout_path = call.stderr_path = tlog;
    int st = -1;
    try {
      st = run_tool(call).status;
    } catch (const ToolInterrupted&) {
      for (const auto* t : {&tsvg, &tpng, &tgp, &tlog}) discard_temp_file(*t);
      throw;  // the old images stay; the caller reports an interruption
    }
    // Only a complete image replaces the previous one (a full disk leaves a truncated file
    // that gnuplot may not even notice).
    f.svg = want_svg && complete_svg(tsvg);
    f.png = complete_png(tpng);
    if (st != 0) {
      f.note = "gnuplot exited with status " + std::to_string(st) + " (see " + name + ".log)";
    } else if ((want_svg && !f.svg) || !f.png) {
      f.note = "gnuplot wrote no complete image (see " + name + ".log)";
    }
    std::error_code ec;
    if (f.svg) {
      commit_temp_file(tsvg, svg);
    } else {
      discard_temp_file(tsvg);
      if (!want_svg) fs::remove(d / (name + ".svg"), ec);  // a figure that has no SVG now
    }
    if (f.png) {
      commit_temp_file(tpng, pngf);
    } else {
      discard_temp_file(tpng);
    }
    if ((want_svg && !f.svg) || !f.png) {
      f.failed = true;
      const bool kept = (want_svg && !f.svg && fs::exists(d / (name + ".svg"), ec)) ||
                        (!f.png && fs::exists(d / (name + ".png"), ec));
      if (kept) f.note += "; the previous image is kept and is not of this run";
      std::fprintf(stderr, "roughgas: warning: figure %s failed: %s\n", name.c_str(),
                   f.note.c_str());
      std::lock_guard lock(g_failures_mutex);
      g_failures.push_back(name + ": " + f.note);
    }
    discard_temp_file(tgp);
    if (f.note.empty()) {
      discard_temp_file(tlog);
      fs::remove(d / (name + ".log"), ec);
    } else {
      commit_temp_file(tlog, dir + "/" + name + ".log");
    }
  } catch (...) {
    for (const auto* t : {&tsvg, &tpng, &tgp, &tlog}) discard_temp_file(*t);
    throw;
  }
  return f;
}

}  // namespace roughgas::reports
