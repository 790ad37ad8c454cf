#include "reports/gnuplot.hpp"

#include <sys/wait.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <future>
#include <memory>
#include <sstream>
#include <stdexcept>

#include "serial/bytes.hpp"

namespace roughgas::reports {

namespace fs = std::filesystem;

std::string shell_quote(const std::string& s) {
  std::string o = "'";
  for (char c : s) {
    if (c == '\'') {
      o += "'\\''";
    } else {
      o += c;
    }
  }
  return o + "'";
}

int run_shell(const std::string& command) {
  const int st = std::system(command.c_str());
  if (st == -1 || !WIFEXITED(st)) return -1;
  return WEXITSTATUS(st);
}

std::string first_output_line(const std::string& command) {
  std::unique_ptr<FILE, int (*)(FILE*)> p(popen((command + " 2>/dev/null").c_str(), "r"), pclose);
  if (!p) return {};
  std::array<char, 512> buf{};
  std::string line;
  if (std::fgets(buf.data(), buf.size(), p.get())) line = buf.data();
  while (std::fgets(buf.data(), buf.size(), p.get())) {
  }
  while (!line.empty() && (line.back() == '\n' || line.back() == '\r')) line.pop_back();
  return line;
}

std::string gnuplot_version() {
  static const std::string v = first_output_line("gnuplot --version");
  return v;
}

std::string pandoc_version() {
  static const std::string v = first_output_line("pandoc --version");
  return v;
}

std::string gp_quote(const std::string& s) {
  std::string o = "'";
  for (char c : s) {
    if (c == '\'') {
      o += "''";  // gnuplot doubles a single quote inside single quotes
    } else {
      o += c;
    }
  }
  return o + "'";
}

namespace {

// pngcairo draws antialiased text; the libgd png terminal is the fallback.
const std::string& png_terminal() {
  static const std::string t = [] {
    return run_shell("gnuplot -e \"set terminal pngcairo\" >/dev/null 2>&1") == 0 ? "pngcairo"
                                                                                  : "png";
  }();
  return t;
}

bool non_empty(const fs::path& p) {
  std::error_code ec;
  return fs::exists(p, ec) && fs::file_size(p, ec) > 0;
}

}  // namespace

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
    const int st = run_shell("cd " + shell_quote(dir) + " && gnuplot " + shell_quote(leaf(tgp)) +
                             " > " + shell_quote(leaf(tlog)) + " 2>&1");
    f.svg = want_svg && non_empty(tsvg);
    f.png = non_empty(tpng);
    if (st != 0) {
      f.note = "gnuplot exited with status " + std::to_string(st) + " (see " + name + ".log)";
    } else if ((want_svg && !f.svg) || !f.png) {
      f.note = "gnuplot wrote no image (see " + name + ".log)";
    }
    std::error_code ec;
    if (f.svg) {
      commit_temp_file(tsvg, svg);
    } else {
      discard_temp_file(tsvg);
      fs::remove(d / (name + ".svg"), ec);
    }
    if (f.png) {
      commit_temp_file(tpng, pngf);
    } else {
      discard_temp_file(tpng);
      fs::remove(d / (name + ".png"), ec);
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
