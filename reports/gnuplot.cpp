#include "reports/gnuplot.hpp"

#include <sys/wait.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <sstream>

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

Figure render_figure(const std::string& dir, const std::string& name, const std::string& caption,
                     const std::string& csv, const std::string& body, int width, int height) {
  Figure f{name, caption, csv, false, false, ""};
  const bool have_gnuplot = !gnuplot_version().empty();
  const std::string png = have_gnuplot ? png_terminal() : "pngcairo";
  std::ostringstream gp;
  gp << "# " << caption << "\n# Data: " << csv << ". Rebuild: gnuplot " << name << ".gp\n"
     << "set datafile separator ','\nset datafile commentschars '#'\n"
     << "set terminal svg size " << width << "," << height
     << " dynamic enhanced font 'Helvetica,14' background '#ffffff'\n"
     << "set output '" << name << ".svg'\n"
     << body << "\nunset multiplot\nset output\n"
     << "set terminal " << png << " size " << width << "," << height
     << " enhanced font 'Helvetica,11' background '#ffffff'\n"
     << "set output '" << name << ".png'\n"
     << body << "\nunset multiplot\nset output\n";
  write_text_atomic(dir + "/" + name + ".gp", gp.str());
  if (!have_gnuplot) {
    f.note = "gnuplot not found: run `gnuplot " + name + ".gp` in " + dir + " to draw it";
    return f;
  }
  const fs::path d(dir);
  std::error_code ec;
  fs::remove(d / (name + ".svg"), ec);
  fs::remove(d / (name + ".png"), ec);
  const int st = run_shell("cd " + shell_quote(dir) + " && gnuplot " + shell_quote(name + ".gp") +
                           " > " + shell_quote(name + ".log") + " 2>&1");
  f.svg = non_empty(d / (name + ".svg"));
  f.png = non_empty(d / (name + ".png"));
  if (st != 0) {
    f.note = "gnuplot exited with status " + std::to_string(st) + " (see " + name + ".log)";
  } else if (!f.svg || !f.png) {
    f.note = "gnuplot wrote no image (see " + name + ".log)";
  } else {
    fs::remove(d / (name + ".log"), ec);
  }
  return f;
}

}  // namespace roughgas::reports
