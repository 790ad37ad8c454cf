// The figures of the reports: each writes one CSV (header line first, so gnuplot reads it with
// `skip 1` and any CSV reader takes it as is) and a gnuplot script beside it.
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

#include <boost/math/special_functions/gamma.hpp>

#include "analysis/summarize.hpp"
#include "reports/report_parts.hpp"
#include "scene/parse.hpp"
#include "scene/write.hpp"
#include "serial/bytes.hpp"

namespace roughgas::reports {

using nlohmann::json;
namespace fs = std::filesystem;

namespace {

// Round-trip precision: the figure's data reads back to the numbers it was drawn from.
std::string num(double x) {
  return g_text(x, 17);
}

// Empty cell (gnuplot: missing) for values a log axis cannot show or that do not exist.
std::string cell(std::optional<double> x, bool positive_only = false) {
  if (!x || !std::isfinite(*x) || (positive_only && *x <= 0)) return "";
  return num(*x);
}

std::optional<double> point_number(const analysis::SweepPoint& p, const std::string& key) {
  const auto* v = point_value(p, key);
  if (!v) return {};
  try {
    return std::stod(*v);
  } catch (const std::exception&) {
    return {};
  }
}

// Points of a one-axis sweep sorted by the numeric value of key.
std::vector<std::pair<double, const analysis::SweepPoint*>> sorted_points(
    const analysis::Sweep& sweep, const std::string& key) {
  std::vector<std::pair<double, const analysis::SweepPoint*>> out;
  for (const auto& p : sweep.points)
    if (const auto x = point_number(p, key)) out.push_back({*x, &p});
  std::sort(out.begin(), out.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
  return out;
}

// DIR/DATA: the header line, then the rows (x, CSV line) in order of x, ties as given
// (simulation points before the theory line's).
void write_rows_by_x(const std::string& dir, const std::string& data, const std::string& header,
                     std::vector<std::pair<double, std::string>> rows) {
  std::stable_sort(rows.begin(), rows.end(),
                   [](const auto& a, const auto& b) { return a.first < b.first; });
  std::ostringstream csv;
  csv << header << "\n";
  for (const auto& r : rows) csv << r.second << "\n";
  write_text_atomic(dir + "/" + data, csv.str());
}

bool wants_log(const std::vector<double>& xs) {
  if (xs.empty()) return false;
  const auto [lo, hi] = std::minmax_element(xs.begin(), xs.end());
  return *lo > 0 && *hi / *lo > 30;
}

const char* kStyle =
    "set grid lc rgb '#dddddd'\nset key top right box opaque\n"
    "set style line 1 lc rgb '#1f77b4' pt 7 ps 0.8 lw 1.5\n"
    "set style line 2 lc rgb '#d62728' pt 5 ps 0.8 lw 1.5\n"
    "set style line 3 lc rgb '#2ca02c' pt 9 ps 0.9 lw 1.5\n"
    "set style line 4 lc rgb '#555555' dt 2 lw 1.5\n"
    "set offsets graph 0.04, graph 0.04, graph 0.06, graph 0.06\n";

// Calls row(line) for every data row of a CSV text: `#` lines and the header row skipped.
template <class Row>
void for_each_csv_row(std::istream& in, Row&& row) {
  std::string line;
  bool header = false;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    if (!header) {
      header = true;
      continue;
    }
    row(line);
  }
}

}  // namespace

std::string figure_markdown(const Figure& f, const std::string& prefix) {
  std::ostringstream o;
  if (f.png) {
    o << "![" << f.caption << "](" << prefix << f.name << ".png)\n\n";
  } else {
    o << "**" << f.caption << "** (no image: " << md_text(f.note) << ")\n\n";
  }
  o << "Files: ";
  if (f.svg) o << "[" << f.name << ".svg](" << prefix << f.name << ".svg), ";
  o << "[data](" << prefix << f.csv << "), [gnuplot script](" << prefix << f.name << ".gp)";
  if (!f.note.empty() && f.png) o << " (" << md_text(f.note) << ")";
  o << ".\n\n";
  return o.str();
}

std::string snapshot_figure_data(const std::string& header, double box,
                                 const std::vector<double>& x, const std::vector<double>& y,
                                 const std::vector<double>& omega) {
  const std::size_t n = x.size();
  std::ostringstream o;
  o << header;
  const auto w = [&](std::size_t i) { return i < omega.size() ? omega[i] : 0.0; };
  if (n <= kMaxSnapshotDisks) {
    o << "# snapshot figure: disks; box " << g_text(box, 17) << "; particles " << n
      << "; cells 0\nx,y,radius,omega_z\n";
    for (std::size_t i = 0; i < n; ++i)
      o << g_text(x[i], 17) << "," << g_text(y[i], 17) << ",1," << g_text(w(i), 17) << "\n";
    return o.str();
  }
  // About 8 disks per cell, at most 160 x 160 cells: a map whose size does not grow with N.
  const int G = std::clamp(static_cast<int>(std::lround(std::sqrt(n / 8.0))), 16, 160);
  const double h = box / G;
  std::vector<double> count(std::size_t(G) * G, 0.0), w2(count.size(), 0.0);
  double w2_all = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const auto cell = [&](double c) {
      const double u = c - box * std::floor(c / box);
      return std::min(G - 1, std::max(0, static_cast<int>(u / h)));
    };
    const std::size_t k = std::size_t(cell(y[i])) * G + cell(x[i]);
    count[k] += 1;
    w2[k] += w(i) * w(i);
    w2_all += w(i) * w(i);
  }
  const double mean_w2 = w2_all / n;
  o << "# snapshot figure: map; box " << g_text(box, 17) << "; particles " << n << "; cells " << G
    << "\n# area_fraction: disk centres per cell times pi a^2 over the cell's area; "
       "spin_temperature: <omega_z^2> in the cell over its mean over all disks\n"
    << "x,y,area_fraction,spin_temperature\n";
  for (int j = 0; j < G; ++j)
    for (int i = 0; i < G; ++i) {
      const std::size_t k = std::size_t(j) * G + i;
      o << g_text((i + 0.5) * h, 17) << "," << g_text((j + 0.5) * h, 17) << ","
        << g_text(count[k] * M_PI / (h * h), 17) << ","
        << (count[k] > 0 && mean_w2 > 0 ? g_text(w2[k] / count[k] / mean_w2, 17) : "NaN") << "\n";
    }
  return o.str();
}

namespace {

// The snapshot figure data of an extended XYZ file (an older run folder), or "" when it cannot
// be read.
std::string snapshot_data_from_xyz(const std::string& xyz) {
  if (!is_regular_file(xyz)) return {};  // (a FIFO would hang the report)
  std::ifstream in(xyz);
  if (!in) return {};
  std::string line;
  std::getline(in, line);
  std::getline(in, line);
  double L = 0;
  if (const auto p = line.find("Lattice=\""); p != std::string::npos)
    L = std::strtod(line.c_str() + p + 9, nullptr);
  if (!(L > 0)) return {};
  std::vector<double> xs, ys, om;
  while (std::getline(in, line)) {
    std::istringstream ls(line);
    std::string sp;
    double x, y, z, vx, vy, vz, rad, w;
    if (!(ls >> sp >> x >> y >> z >> vx >> vy >> vz >> rad >> w)) continue;
    xs.push_back(x), ys.push_back(y), om.push_back(w);
  }
  if (xs.empty()) return {};
  return snapshot_figure_data("# from " + fs::path(xyz).filename().string() + "\n", L, xs, ys, om);
}

}  // namespace

std::optional<Figure> snapshot_figure(const std::string& dir, const std::string& src_dir,
                                      const std::string& name, const std::string& caption) {
  const std::string src = src_dir + "/" + kSnapshotFigureData;
  std::string text;
  if (is_regular_file(src)) {
    text = read_text_file(src);
  } else {
    text = snapshot_data_from_xyz(src_dir + "/snapshot.xyz");
  }
  if (text.empty()) return {};
  // The "# snapshot figure:" line: kind, box, particles, cells.
  const auto at = text.find("# snapshot figure: ");
  if (at == std::string::npos) return {};
  const std::string info = text.substr(at, text.find('\n', at) - at);
  const bool map = info.find(": map;") != std::string::npos;
  const auto number = [&](const std::string& label) {
    const auto p = info.find("; " + label + " ");
    return p == std::string::npos ? 0.0 : std::strtod(info.c_str() + p + label.size() + 3, nullptr);
  };
  const double L = number("box");
  const auto n = static_cast<std::size_t>(number("particles"));
  if (!(L > 0) || n == 0) return {};
  // The figure's data beside it (the run folder's own file when drawn there).
  std::string data = kSnapshotFigureData;
  if (fs::weakly_canonical(dir) != fs::weakly_canonical(src_dir) || !fs::exists(src)) {
    data = name + "_data.csv";
    write_text_atomic(dir + "/" + data, text);
  }
  std::ostringstream gp;
  gp << kStyle << "set offsets 0, 0, 0, 0\nunset key\nset size ratio -1\nset xrange [0:" << num(L)
     << "]\nset yrange [0:" << num(L) << "]\nset xlabel 'x / a'\nset ylabel 'y / a'\n";
  if (!map) {
    // Colour range ±2.5 sigma_omega, symmetric so zero spin is the middle of the palette.
    double s2 = 0;
    std::istringstream in(text);
    std::size_t rows = 0;
    for_each_csv_row(in, [&](const std::string& line) {
      const double w = std::strtod(line.c_str() + line.rfind(',') + 1, nullptr);
      s2 += w * w, ++rows;
    });
    const double cb = std::max(1e-12, 2.5 * std::sqrt(s2 / std::max<std::size_t>(rows, 1)));
    gp << "set cblabel 'ω_z'\nset palette defined (0 '#3b4cc0', 1 '#dddddd', 2 '#b40426')\n"
       << "set cbrange [" << num(-cb) << ":" << num(cb) << "]\nset title "
       << gp_quote("N = " + std::to_string(n) +
                   ", disks to scale, coloured by spin; periodic images at the edges")
       << "\n"
       // The box is periodic: a disk across an edge shows on both sides. Each of the nine
       // images keeps only the disks that reach into the box (others are NaN, not drawn).
       << "L = " << num(L) << "\nnear(u) = (u > -1.5 && u < L + 1.5) ? u : NaN\n"
       << "plot for [i=-1:1] for [j=-1:1] '" << data
       << "' skip 1 using (near($1 + i*L)):(near($2 + j*L)):3:4 with circles lc palette fs "
          "solid 0.9 noborder notitle\n";
    // gnuplot's SVG spends about 1.8 kB per disk (1.8 MB at N = 1024) and a quarter second
    // to draw it: an SVG only up to 512 disks, the PNG always.
    return render_figure(dir, name, caption, data, gp.str(), 760, 700, n <= 512);
  }
  const int G = static_cast<int>(number("cells"));
  const double mean_nu = n * M_PI / (L * L);
  gp << "set multiplot layout 1,2 title "
     << gp_quote("N = " + std::to_string(n) + ": coarse-grained on " + std::to_string(G) + " × " +
                 std::to_string(G) + " cells (about " + fmt(double(n) / (G * G), 2) +
                 " disks each)")
     << "\nset title '(a) local area fraction ν'\nset cblabel 'ν'\n"
     << "set palette defined (0 '#ffffff', 1 '#6baed6', 2 '#08306b')\nset cbrange [0:"
     << num(std::min(0.9069, 2.5 * mean_nu)) << "]\nplot '" << data
     << "' skip 1 using 1:2:3 with image notitle\n"
     << "set title '(b) local spin temperature ⟨ω_z^2⟩_{cell} / ⟨ω_z^2⟩'\n"
     << "set cblabel 'T_{rot} / ⟨T_{rot}⟩'\nset logscale cb\nset cbrange [0.25:4]\n"
     << "set cbtics ('1/4' 0.25, '1/2' 0.5, '1' 1, '2' 2, '4' 4)\n"
     << "set palette defined (0 '#3b4cc0', 1 '#eeeeee', 2 '#b40426')\nplot '" << data
     << "' skip 1 using 1:2:4 with image notitle\nunset logscale cb\n";
  // The map is G x G pixels of data: its SVG stays small too.
  return render_figure(dir, name, caption, data, gp.str(), 1300, 640, true);
}

std::optional<Figure> distributions_figure(const std::string& dir, const analysis::Summary& summary,
                                           const std::string& histograms_csv,
                                           const std::string& name, const std::string& caption) {
  if (!is_regular_file(histograms_csv)) return {};
  std::ifstream in(histograms_csv);
  if (!in) return {};
  struct Bin {
    double lo, hi, count, density;
  };
  std::map<std::string, std::vector<Bin>> h;
  for_each_csv_row(in, [&](const std::string& line) {
    std::stringstream ls(line);
    std::string q, lo, hi, c, d;
    std::getline(ls, q, ',');
    std::getline(ls, lo, ',');
    std::getline(ls, hi, ',');
    std::getline(ls, c, ',');
    std::getline(ls, d, ',');
    if (lo.find("inf") != std::string::npos || hi.find("inf") != std::string::npos) return;
    h[q].push_back({std::stod(lo), std::stod(hi), std::stod(c), std::stod(d)});
  });
  if (h.empty()) return {};
  const auto fit = [&](const std::string& q, double x) -> std::optional<double> {
    const auto it = summary.fits.find(q);
    if (it == summary.fits.end() || !it->second.fit.converged) return {};
    const auto& f = it->second.fit;
    return f.A * std::exp(-f.B * std::pow(std::abs(x), f.alpha));
  };
  const std::vector<std::string> qs = {"omega", "v"};
  // The paper's exponents (Fig. 3): the generalized normal of unit variance with that alpha.
  const std::map<std::string, double> paper_alpha = {{"omega", 1.92}, {"v", 1.41}};
  const auto paper_density = [](double alpha, double x) {
    const double s = std::sqrt(std::tgamma(1 / alpha) / std::tgamma(3 / alpha));
    return alpha / (2 * s * std::tgamma(1 / alpha)) * std::exp(-std::pow(std::abs(x) / s, alpha));
  };
  // The fit's mean density over a bin, (1/w) ∫ A exp(−B|x|^α) dx, from the regularized
  // incomplete gamma function: the residuals compare counts with the model's expected counts,
  // not with the density at the bin centre.
  const auto fit_bin_mean = [&](const std::string& q, double lo,
                                double hi) -> std::optional<double> {
    const auto it = summary.fits.find(q);
    if (it == summary.fits.end() || !it->second.fit.converged || !(hi > lo)) return {};
    const auto& f = it->second.fit;
    if (!(f.alpha > 0 && f.B > 0 && f.A > 0)) return {};
    const double a = 1 / f.alpha, c = f.A * std::tgamma(a) / (f.alpha * std::pow(f.B, a));
    const auto G = [&](double x) {
      const double z = f.B * std::pow(std::abs(x), f.alpha);
      return (x < 0 ? -c : c) * boost::math::gamma_p(a, z);
    };
    return (G(hi) - G(lo)) / (hi - lo);
  };
  // The window the fit used (|x| ≤ x_max), drawn on the figure.
  const auto window = [&](const std::string& q) -> std::optional<analysis::Interval> {
    const auto it = summary.fits.find(q);
    if (it == summary.fits.end() || !it->second.fit.converged) return {};
    return it->second.fit.range;
  };
  std::size_t nb = 0;
  for (const auto& q : qs)
    if (h.count(q)) nb = std::max(nb, h[q].size());
  // count / density = total × width, the same for every bin of one quantity.
  std::map<std::string, double> total_width;
  for (const auto& q : qs)
    if (h.count(q))
      for (const auto& b : h[q])
        if (b.count > 0 && b.density > 0) {
          total_width[q] = b.count / b.density;
          break;
        }
  std::ostringstream csv;
  csv << provenance_line(summary)
      << "# density: count / (total * width); low, high: the central 68 % Poisson (Garwood) "
         "interval of the count, as densities; ratio: density over the fit's mean density in "
         "the bin (low, high likewise); pull: (count - expected)/sqrt(expected) with the fit's "
         "expected count\n"
      << "x,omega_density,omega_low,omega_high,omega_fit,omega_paper,v_density,v_low,v_high,"
         "v_fit,v_paper,gaussian,omega_ratio,omega_ratio_low,omega_ratio_high,omega_pull,"
         "v_ratio,v_ratio_low,v_ratio_high,v_pull\n";
  // The residual panels' y range: that of the well-filled bins (expected count >= 10), within
  // [0.3, 3]; a fixed range, so that points beyond it are left out rather than drawn outside
  // the panel.
  std::map<std::string, std::pair<double, double>> ratio_range;
  const auto& ref = h.count("omega") ? h["omega"] : h["v"];
  double x_lo = ref.empty() ? -1 : ref.front().lo, x_hi = ref.empty() ? 1 : ref.back().hi;
  for (std::size_t i = 0; i < nb && i < ref.size(); ++i) {
    const double x = 0.5 * (ref[i].lo + ref[i].hi);
    csv << num(x);
    std::ostringstream residuals;
    for (const auto& q : qs) {
      std::optional<double> lo_d, hi_d;
      if (h.count(q) && i < h[q].size() && h[q][i].count > 0) {
        const auto& b = h[q][i];
        // Garwood: [P^-1(n, 0.1587), P^-1(n + 1, 0.8413)] of the regularized gamma: a single
        // count still has a lower error (0.173) a log axis can show.
        const double per_count = b.density / b.count;
        lo_d = boost::math::gamma_p_inv(b.count, 0.15865525393145707) * per_count;
        hi_d = boost::math::gamma_p_inv(b.count + 1, 0.8413447460685429) * per_count;
        csv << "," << num(b.density) << "," << num(*lo_d) << "," << num(*hi_d);
      } else {
        csv << ",,,";
      }
      csv << "," << (h.count(q) ? cell(fit(q, x), true) : "") << ","
          << (h.count(q) ? num(paper_density(paper_alpha.at(q), x)) : "");
      // Residuals: where the fit expects at least 0.5 counts (a ratio of empty tail bins says
      // nothing).
      std::optional<double> mean, expected;
      if (h.count(q) && i < h[q].size() && total_width.count(q))
        mean = fit_bin_mean(q, h[q][i].lo, h[q][i].hi);
      if (mean) expected = *mean * total_width[q];
      if (expected && *expected >= 10 && h[q][i].count > 0) {
        auto [it, fresh] = ratio_range.try_emplace(q, 1.0, 1.0);
        it->second.first = std::min(it->second.first, lo_d ? *lo_d / *mean : 1.0);
        it->second.second = std::max(it->second.second, hi_d ? *hi_d / *mean : 1.0);
      }
      if (expected && *expected >= 0.5) {
        const auto& b = h[q][i];
        residuals << "," << (b.count > 0 ? num(b.density / *mean) : "0") << ","
                  << (lo_d ? num(*lo_d / *mean) : "0") << ","
                  << (hi_d ? num(*hi_d / *mean)
                           : num(boost::math::gamma_p_inv(1.0, 0.8413447460685429) /
                                 total_width[q] / *mean))
                  << "," << num((b.count - *expected) / std::sqrt(*expected));
      } else {
        residuals << ",,,,";
      }
    }
    csv << "," << num(std::exp(-0.5 * x * x) / std::sqrt(2 * M_PI)) << residuals.str() << "\n";
  }
  const std::string data = name + "_distributions.csv";
  write_text_atomic(dir + "/" + data, csv.str());
  std::ostringstream gp;
  // Each distribution above its residual panel (data over the fit's expected density, with
  // 68 % Poisson bars), on one x axis; dotted verticals mark the window the fit used.
  const int panels = h.size() > 1 ? 2 : 1;
  gp << kStyle << "set offsets 0, 0, 0, 0\nset xrange [" << num(x_lo) << ":" << num(x_hi)
     << "]\nset lmargin 10\nset rmargin 2\nset multiplot\n";
  int col = 2, rcol = 13, panel = 0;
  for (const auto& q : qs) {
    if (h.count(q)) {
      const std::string a = obs_text_both(summary, "alpha_" + q);
      const std::string sym = q == "omega" ? "ω" : "v";
      const bool spheres = summary.scene.model.dimension == 3;  // components pooled
      const double x0 = double(panel) / panels, w = 1.0 / panels;
      const auto win = window(q);
      std::string win_text;
      const auto rr = ratio_range.count(q) ? ratio_range[q] : std::pair{0.5, 2.0};
      const double pad = 0.05 * (rr.second - rr.first);
      const double rlo = std::max(0.3, rr.first - pad), rhi = std::min(3.0, rr.second + pad);
      gp << "unset arrow\n";
      if (win) {
        const double xm = std::max(std::abs(win->lo), std::abs(win->hi));
        win_text = ", fitted over |x| ≤ " + g_text(xm, 3) + "σ";
        for (const double xv : {win->lo, win->hi})
          gp << "set arrow from " << num(xv) << ", graph 0 to " << num(xv)
             << ", graph 1 nohead dt 3 lw 1.5 lc rgb '#d62728' back\n";
      }
      gp << "set origin " << num(x0) << ", 0.3\nset size " << num(w) << ", 0.7\n"
         << "set bmargin 0.5\nset tmargin 2.5\nset format x ''\nunset xlabel\n"
         << "set logscale y\nset format y '10^{%L}'\nset yrange [1e-7:1]\n"
         << "set key bottom center box opaque samplen 2.5 spacing 1.1 font ',10'\n"
         << "set title "
         << gp_quote((q == "omega" ? (spheres ? "(a) spin components" : "(a) spin ω_z")
                                   : "(b) velocity components") +
                     win_text)
         << "\nset ylabel 'probability density'\n"
         << "plot '" << data << "' skip 1 using 1:" << col << ":" << col + 1 << ":" << col + 2
         << " with yerrorbars ls 1 title 'simulation (68 % Poisson)', '' skip 1 using 1:" << col + 3
         << " with lines ls 2 dt 2 title " << gp_quote("fit, α = " + a)
         << ", '' skip 1 using 1:" << col + 4 << " with lines ls 3 dt 4 title "
         << gp_quote(std::string(spheres ? "paper (2D), α = " : "paper, α = ") +
                     std::string(q == "omega" ? "1.92(6)" : "1.41(6)"))
         << ", '' skip 1 using 1:12 with lines ls 4 dt 1 lc rgb '#000000' title 'Gaussian "
            "(Maxwellian)'\n"
         << "set origin " << num(x0) << ", 0\nset size " << num(w) << ", 0.3\n"
         << "set tmargin 0.5\nset bmargin 3.5\nset format x '%g'\nunset logscale y\n"
         << "set format y '%g'\nset yrange [" << num(rlo) << ":" << num(rhi)
         << "]\nunset key\nunset title\n"
         << "set xlabel " << gp_quote("(" + sym + " − ⟨" + sym + "⟩)/σ") << "\n"
         << "set ylabel 'data / fit'\n"
         << "plot 1 with lines ls 4 lc rgb '#000000', '" << data << "' skip 1 using 1:" << rcol
         << ":" << rcol + 1 << ":" << rcol + 2 << " with yerrorbars ls 1 ps 0.5\n";
      ++panel;
    }
    col += 5;
    rcol += 4;
  }
  gp << "unset multiplot\n";
  return render_figure(dir, name, caption, data, gp.str(), 1200, 760);
}

std::optional<Figure> alpha_range_figure(const std::string& dir, const analysis::Summary& summary,
                                         const std::string& name, const std::string& caption) {
  const std::vector<std::string> qs = {"omega", "v"};
  const std::map<std::string, std::pair<double, double>> paper = {{"omega", {1.92, 0.06}},
                                                                  {"v", {1.41, 0.06}}};
  std::map<double, std::map<std::string, analysis::RangePoint>> rows;
  std::vector<std::string> present;
  for (const auto& q : qs) {
    const auto it = summary.fits.find(q);
    if (it == summary.fits.end() || it->second.alpha_vs_range.empty()) continue;
    present.push_back(q);
    for (const auto& p : it->second.alpha_vs_range)
      if (p.converged) rows[p.x_max][q] = p;
  }
  if (present.empty() || rows.empty()) return {};
  std::ostringstream csv;
  csv << provenance_line(summary)
      << "# alpha of the likelihood fit over |x| <= x_max (fits.*.alpha_vs_range); error: the "
         "likelihood Hessian's (samples within a replica are correlated: too small)\n"
      << "x_max,alpha_omega,alpha_omega_error,alpha_v,alpha_v_error\n";
  for (const auto& [x, by] : rows) {
    csv << num(x);
    for (const auto& q : qs) {
      const auto it = by.find(q);
      if (it == by.end()) {
        csv << ",,";
      } else {
        csv << "," << num(it->second.alpha) << "," << num(it->second.alpha_error);
      }
    }
    csv << "\n";
  }
  const std::string data = name + ".csv";
  write_text_atomic(dir + "/" + data, csv.str());
  const double x_min = rows.begin()->first, x_max = rows.rbegin()->first;
  std::ostringstream gp;
  gp << kStyle << "set key top right box opaque font ',10'\nset xrange [" << num(x_min - 0.5) << ":"
     << num(x_max + 0.5) << "]\nset xlabel 'fit window |x| ≤ x_{max} (units of σ)'\n"
     << "set ylabel 'α'\nset style fill transparent solid 0.25 noborder\n"
     << "set multiplot layout 1," << present.size() << "\n";
  for (const auto& q : present) {
    const int col = q == "omega" ? 2 : 4;
    const auto [pv, pe] = paper.at(q);
    const auto* a = summary.find("alpha_" + q);
    const auto* k = summary.find("kurtosis_" + q);
    const bool spheres = summary.scene.model.dimension == 3;  // components pooled
    gp << "set title "
       << gp_quote(q == "omega" ? (spheres ? "(a) spin components" : "(a) spin ω_z")
                                : "(b) velocity components")
       << "\nplot '+' using 1:(" << num(pv - pe) << "):(" << num(pv + pe)
       << ") with filledcurves lc rgb '#2ca02c' title "
       << gp_quote(std::string(spheres ? "paper (2D), α = " : "paper, α = ") +
                   (q == "omega" ? "1.92(6)" : "1.41(6)"));
    if (k && k->alpha_from_kurtosis)
      gp << ", " << num(*k->alpha_from_kurtosis) << " with lines ls 4 title "
         << gp_quote("α of the kurtosis, " + g_text(*k->alpha_from_kurtosis, 4));
    gp << ", '" << data << "' skip 1 using 1:" << col << ":" << col + 1
       << " with yerrorbars ls 1 title 'likelihood fit over |x| ≤ x_{max}', '' skip 1 using 1:"
       << col << " with lines ls 1 notitle";
    if (a && a->error)
      gp << ", '-' using 1:2:3 with yerrorbars ls 2 ps 1.4 title "
         << gp_quote("quoted α = " + obs_text_both(summary, "alpha_" + q));
    gp << "\n";
    if (a && a->error) {
      const auto& r = summary.fits.at(q).fit.range;
      gp << num(std::max(std::abs(r.lo), std::abs(r.hi))) << "," << num(a->value) << ","
         << num(*a->error) << "\ne\n";  // the data separator is ','
    }
  }
  gp << "unset multiplot\n";
  return render_figure(dir, name, caption, data, gp.str(), 1200, 480);
}

std::string axis_symbol(const std::string& key, bool enhanced) {
  static const std::map<std::string, std::pair<std::string, std::string>> symbols = {
      {"collision.r", {"r", "r"}},
      {"collision.r_t", {"r_t", "r_{t}"}},
      {"collision.tc", {"t_c", "t_{c}"}},
      {"system.N", {"N", "N"}},
      {"system.area_fraction", {"ν", "ν"}},
      {"system.q", {"q", "q"}},
      {"driving.rotational.f_dr", {"f_dr", "f_{dr}"}},
      {"driving.rotational.T_dr", {"T_dr", "T_{dr}"}},
      {"driving.translational.f_dr", {"f_dr (translational)", "f_{dr}^{tr}"}},
      {"driving.translational.T_dr", {"T_dr (translational)", "T_{dr}^{tr}"}}};
  if (const auto it = symbols.find(key); it != symbols.end())
    return enhanced ? it->second.second : it->second.first;
  std::string tail = key.substr(key.rfind('.') + 1);
  if (!enhanced) return tail;
  if (const auto u = tail.find('_'); u != std::string::npos && u + 1 < tail.size())
    tail = tail.substr(0, u) + "_{" + tail.substr(u + 1) + "}";
  return tail;
}

namespace {

// The mean-field steady state of `scene` with `key` set to x (as --set would), or nullopt where
// the scene refuses that value or no steady state exists.
std::optional<theory::SteadyState> steady_at(const std::string& toml, const std::string& key,
                                             double x) {
  for (const std::string& v : {g_text(x, 12), std::to_string(std::lround(x))}) {
    try {
      const Scene sc = parse_scene_string(toml, {key + "=" + v});
      const auto th = analysis::theory_for(sc);
      if (!th.driven || !th.prediction.steady.exists) return {};
      return th.prediction.steady;
    } catch (const std::exception&) {
    }
  }
  return {};
}

// x values for a dense theory curve over [lo, hi]: log-spaced when the axis is.
std::vector<double> dense_axis(double lo, double hi, bool log_axis, int n = 120) {
  std::vector<double> xs;
  for (int i = 0; i <= n; ++i) {
    const double t = double(i) / n;
    xs.push_back(log_axis ? lo * std::pow(hi / lo, t) : lo + (hi - lo) * t);
  }
  return xs;
}

}  // namespace

std::optional<Figure> sweep_figure(const std::string& dir, const analysis::Sweep& sweep,
                                   const std::string& name) {
  if (sweep.vary.empty() || sweep.vary.size() > 2) return {};
  for (const auto& a : sweep.vary)
    if (a.size() != 1) return {};
  // x: the first axis; a second axis makes a family of curves, one per value.
  const std::string key = sweep.vary[0][0];
  const std::string family = sweep.vary.size() == 2 ? sweep.vary[1][0] : "";
  const auto pts = sorted_points(sweep, key);
  if (pts.size() < 2) return {};
  std::vector<std::string> members;  // family values, in order of first appearance
  for (const auto& [x, p] : pts) {
    const auto* v = family.empty() ? nullptr : point_value(*p, family);
    const std::string f = v ? *v : "";
    if (std::find(members.begin(), members.end(), f) == members.end()) members.push_back(f);
  }
  std::vector<double> xs;
  for (const auto& [x, p] : pts) xs.push_back(x);
  const bool log_x = wants_log(xs);
  // One table: each row is a simulation point (columns 3-8, the exponents 12-17) or a theory
  // point (9-11), with its family index in column 2; one block per family (gnuplot's
  // `index`), sorted by x.
  std::ostringstream blocks;
  bool has_alpha = false;
  for (std::size_t m = 0; m < members.size(); ++m) {
    std::vector<std::pair<double, std::string>> rows;
    std::string toml;
    for (const auto& [x, p] : pts) {
      const auto* v = family.empty() ? nullptr : point_value(*p, family);
      if ((v ? *v : "") != members[m]) continue;
      std::ostringstream r;
      r << num(x) << "," << m;
      for (const char* k : {"T_tr", "T_rot", "R"})
        r << "," << cell(obs_value(p->summary, k)) << "," << cell(obs_error(p->summary, k));
      r << ",,,";
      for (const char* k : {"alpha_omega", "alpha_v"}) {
        const auto* o = p->summary.find(k);
        r << "," << cell(obs_value(p->summary, k)) << "," << cell(obs_error(p->summary, k)) << ","
          << cell(o ? o->systematic_fit_range : std::nullopt);
        has_alpha = has_alpha || obs_value(p->summary, k);
      }
      rows.push_back({x, r.str()});
      if (toml.empty()) toml = scene_to_toml(p->summary.scene);
    }
    if (toml.empty()) continue;
    for (const double x : dense_axis(xs.front(), xs.back(), log_x)) {
      const auto mf = steady_at(toml, key, x);
      if (!mf) continue;
      rows.push_back({x, num(x) + "," + std::to_string(m) + ",,,,,,," + num(mf->T_tr) + "," +
                             num(mf->T_rot) + "," + num(mf->R) + ",,,,,,"});
    }
    std::stable_sort(rows.begin(), rows.end(),
                     [](const auto& a, const auto& b) { return a.first < b.first; });
    if (m) blocks << "\n\n";
    for (const auto& r : rows) blocks << r.second << "\n";
  }
  const std::string data = name + ".csv";
  const std::string sym = axis_symbol(key, false), esym = axis_symbol(key, true);
  std::string header = provenance_line(sweep) +
                       "# points: simulation, one standard error; *_mf: mean field computed "
                       "densely along " +
                       key + " (theory_for)";
  if (!family.empty()) header += "; family: index of the value of " + family;
  write_text_atomic(dir + "/" + data, header + "\n" + key +
                                          ",family,T_tr,T_tr_error,T_rot,T_rot_error,R,R_error,"
                                          "T_tr_mf,T_rot_mf,R_mf,alpha_omega,alpha_omega_error,"
                                          "alpha_omega_systematic,alpha_v,alpha_v_error,"
                                          "alpha_v_systematic\n" +
                                          blocks.str());
  const std::vector<std::string> colours = {"#1f77b4", "#d62728", "#2ca02c", "#9467bd",
                                            "#ff7f0e", "#8c564b", "#e377c2", "#17becf"};
  std::ostringstream gp;
  // The keys inside the panels, small, in head room above the data: the panels keep the
  // figure's width and no key hides a point.
  gp << kStyle
     << "set key inside top left Left reverse samplen 2 font ',9' noopaque nobox\n"
        "set offsets graph 0.04, graph 0.04, graph 0.3, graph 0.06\n"
     << (log_x ? "set logscale x\n" : "") << "set xlabel " << gp_quote(esym) << "\n"
     << "set multiplot layout 1," << (has_alpha ? 3 : 2) << "\n";
  // The exponents' bars: statistical and fit-range systematic in quadrature.
  const std::string total_13 = "(sqrt($13**2 + ($14 == $14 ? $14**2 : 0)))",
                    total_16 = "(sqrt($16**2 + ($17 == $17 ? $17**2 : 0)))";
  if (family.empty()) {
    gp << "set title '(a) temperatures'\nset ylabel 'T / T_0'\nplot '" << data
       << "' skip 2 using 1:5:6 with yerrorbars ls 1 title 'T_{rot}', '' skip 2 using 1:10 "
          "with lines ls 1 dt 2 title 'T_{rot} mean field', '' skip 2 using 1:3:4 with "
          "yerrorbars ls 2 title 'T_{tr}', '' skip 2 using 1:9 with lines ls 2 dt 2 title "
          "'T_{tr} mean field'\n"
       << "set title '(b) R = T_{rot}/T_{tr}'\nset ylabel 'R'\nplot '" << data
       << "' skip 2 using 1:7:8 with yerrorbars ls 1 title 'simulation', '' skip 2 using 1:11 "
          "with lines ls 4 title 'mean field'\n";
    if (has_alpha)
      gp << "set title '(c) exponents α'\nset ylabel 'α'\nplot '" << data
         << "' skip 2 using 1:12:" << total_13
         << " with yerrorbars ls 1 title 'α_{ω}', '' skip 2 using 1:15:" << total_16
         << " with yerrorbars ls 2 title 'α_{v}'\n";
  } else {
    const std::string fsym = axis_symbol(family, true);
    for (int panel = 0; panel < 2; ++panel) {
      const int y = panel == 0 ? 5 : 7, mf = panel == 0 ? 10 : 11;
      gp << "set title " << gp_quote(panel == 0 ? "(a) T_{rot}" : "(b) R = T_{rot}/T_{tr}")
         << "\nset ylabel " << gp_quote(panel == 0 ? "T_{rot} / T_0" : "R") << "\nplot ";
      for (std::size_t m = 0; m < members.size(); ++m) {
        const std::string lc = " lc rgb '" + colours[m % colours.size()] + "'";
        // The family's key once, in the first panel; the colours say the rest.
        gp << (m ? ", " : "") << "'" << data << "' skip 2 index " << m << " using 1:" << y << ":"
           << y + 1 << " with yerrorbars pt 7 ps 0.8" << lc << " "
           << (panel == 0 ? "title " + gp_quote(fsym + " = " + members[m]) : "notitle")
           << ", '' skip 2 index " << m << " using 1:" << mf << " with lines lw 1.5 dt 2" << lc
           << " notitle";
      }
      gp << "\n";
    }
    if (has_alpha) {
      gp << "set title '(c) α_{ω} (filled), α_{v} (open)'\nset ylabel 'α'\nplot ";
      for (std::size_t m = 0; m < members.size(); ++m) {
        const std::string lc = " lc rgb '" + colours[m % colours.size()] + "'";
        gp << (m ? ", " : "") << "'" << data << "' skip 2 index " << m << " using 1:12:" << total_13
           << " with yerrorbars pt 7 ps 0.8" << lc << " notitle, '' skip 2 index " << m
           << " using 1:15:" << total_16 << " with yerrorbars pt 6 ps 0.8" << lc << " notitle";
      }
      gp << "\n";
    }
  }
  const std::string alpha_words =
      has_alpha ? "; α_ω and α_v with statistical and fit-range errors in quadrature" : "";
  const std::string caption =
      family.empty()
          ? "R and temperatures against " + sym +
                " (points: simulation, ±1 standard error; dashed: mean field, computed densely "
                "from the theory" +
                alpha_words + ")"
          : "T_rot and R against " + sym + ", one curve per " + axis_symbol(family, false) +
                " (points: simulation, ±1 standard error; dashed: mean field, computed densely" +
                alpha_words + ")";
  return render_figure(dir, name, caption, data, gp.str(), has_alpha ? 1500 : 1100, 520);
}

FdrCheck fdr_check(const analysis::Sweep& sweep) {
  FdrCheck c;
  for (const auto& axis : sweep.vary)
    for (const auto& k : axis)
      if (k.find("f_dr") != std::string::npos && c.key.empty()) c.key = k;
  if (c.key.empty()) return c;
  const auto pts = sorted_points(sweep, c.key);
  if (pts.size() < 2) {
    c.conclusion = "Fewer than two driving frequencies: nothing to compare.";
    return c;
  }
  const auto& ref_point = *pts.back().second;
  const auto& ref = ref_point.summary;
  const auto text = [](const analysis::SweepPoint& p, const std::string& k) {
    const auto* v = point_value(p, k);
    return v ? *v : std::string();
  };
  // Agreement: every one of T_tr, T_rot, R within 2 combined standard errors of the
  // highest-frequency point (where kicks are densest, closest to continuous driving).
  std::vector<double> worst(pts.size(), 0.0);
  std::vector<std::string> worst_key(pts.size());
  for (std::size_t i = 0; i < pts.size(); ++i) {
    for (const char* k : {"T_tr", "T_rot", "R"}) {
      const auto& si = pts[i].second->summary;
      const auto a = obs_value(si, k), ea = obs_error(si, k);
      const auto b = obs_value(ref, k), eb = obs_error(ref, k);
      if (!a || !b || !ea || !eb) continue;
      const double s = std::hypot(*ea, *eb);
      const double z = s > 0 ? std::abs(*a - *b) / s : (*a == *b ? 0.0 : INFINITY);
      if (z > worst[i]) worst[i] = z, worst_key[i] = k;
    }
  }
  std::size_t first_ok = pts.size() - 1;
  while (first_ok > 0 && worst[first_ok - 1] < 2.0) --first_ok;
  c.f_agree = pts[first_ok].first;
  const auto& agree_point = *pts[first_ok].second;
  const auto& agree = agree_point.summary;
  std::ostringstream o;
  o << "Reference: the highest frequency, " << c.key << " = " << text(ref_point, c.key)
    << " (collision rate there " << obs_text(ref, "collision_rate") << "). ";
  if (first_ok == 0) {
    o << "All " << pts.size() << " frequencies, down to " << c.key << " = "
      << text(agree_point, c.key) << " (collision rate " << obs_text(agree, "collision_rate")
      << "), give T_tr, T_rot and R within 2 combined standard errors of the reference: "
         "within these errors the steady state does not depend on f_dr over this range.";
  } else {
    const auto& below_point = *pts[first_ok - 1].second;
    const auto& below = below_point.summary;
    const auto rate = obs_value(agree, "collision_rate");
    o << "From " << c.key << " = " << text(agree_point, c.key) << " on (collision rate "
      << obs_text(agree, "collision_rate");
    if (rate && *rate > 0) o << ", f_dr / collision rate = " << fmt(pts[first_ok].first / *rate, 2);
    o << ") T_tr, T_rot and R agree with the reference within 2 combined standard errors; at "
      << c.key << " = " << text(below_point, c.key) << " " << worst_key[first_ok - 1] << " = "
      << obs_text(below, worst_key[first_ok - 1]) << " differs from the reference "
      << obs_text(ref, worst_key[first_ok - 1]) << " by " << fmt(worst[first_ok - 1], 2)
      << " standard errors: below " << text(agree_point, c.key)
      << " the steady state depends on the driving frequency.";
  }
  c.conclusion = o.str();
  return c;
}

std::optional<Figure> fdr_figure(const std::string& dir, const analysis::Sweep& sweep,
                                 const std::string& name) {
  const auto c = fdr_check(sweep);
  if (c.key.empty()) return {};
  const auto pts = sorted_points(sweep, c.key);
  if (pts.size() < 2) return {};
  std::ostringstream csv;
  csv << provenance_line(sweep)
      << "f_dr,T_rot,T_rot_error,T_tr,T_tr_error,R,R_error,T_rot_mf,T_tr_mf,R_mf,"
         "collision_rate\n";
  for (const auto& [x, p] : pts) {
    csv << num(x);
    for (const char* k : {"T_rot", "T_tr", "R"})
      csv << "," << cell(obs_value(p->summary, k)) << "," << cell(obs_error(p->summary, k));
    for (const char* k : {"T_rot", "T_tr", "R"})
      csv << "," << cell(theory_number(p->summary.theory, k));
    csv << "," << cell(obs_value(p->summary, "collision_rate")) << "\n";
  }
  const std::string data = name + ".csv";
  write_text_atomic(dir + "/" + data, csv.str());
  std::ostringstream gp;
  gp << kStyle
     << "set key below\nset logscale x\nset xlabel 'f_{dr} (H_{dr} = f_{dr} T_{dr} fixed)'\n"
     << "set multiplot layout 1,3\n";
  // Dotted line: from here on the values agree with the highest-frequency point.
  if (c.f_agree)
    gp << "set arrow from " << num(*c.f_agree) << ", graph 0 to " << num(*c.f_agree)
       << ", graph 1 nohead dt 3 lc rgb '#888888'\n";
  const char* titles[] = {"(a) T_{rot}", "(b) T_{tr}", "(c) R"};
  for (int i = 0; i < 3; ++i) {
    gp << "set title '" << titles[i] << "'\nset ylabel ''\nplot '" << data
       << "' skip 1 using 1:" << 2 + 2 * i << ":" << 3 + 2 * i
       << " with yerrorbars ls 1 title 'simulation', '' skip 1 "
       << "using 1:" << 8 + i << " with lines ls 4 title 'mean field'";
    gp << "\n";
  }
  std::string caption =
      "Driving-frequency check: T_rot, T_tr and R against f_dr at fixed H_dr (±1 standard "
      "error; dashed: mean field, which does not depend on f_dr";
  if (c.f_agree)
    caption += "; dotted: f_dr = " + num(*c.f_agree) +
               ", from which on T_tr, T_rot and R all agree with the highest frequency within 2 "
               "combined standard errors";
  return render_figure(dir, name, caption + ")", data, gp.str(), 1300, 450);
}

std::optional<Figure> paper_fig2(const std::string& dir, const analysis::Sweep& sweep,
                                 const std::string& name) {
  const auto pts = sorted_points(sweep, "collision.r");
  if (pts.empty()) return {};
  const Scene& scene = pts.front().second->summary.scene;
  const auto mf0 = mean_field_steady(scene, 0.0);
  if (!mf0) return {};
  // One table: simulation rows and a dense log-spaced theory line, sorted by r.
  std::vector<std::pair<double, std::string>> rows;
  for (const auto& [x, p] : pts) {
    const auto mf = mean_field_steady(p->summary.scene);
    const auto T = obs_value(p->summary, "T_rot"), eT = obs_error(p->summary, "T_rot");
    std::ostringstream r;
    r << num(x) << "," << cell(T ? std::optional<double>(*T / mf0->T_rot) : std::nullopt) << ","
      << cell(eT ? std::optional<double>(*eT / mf0->T_rot) : std::nullopt) << ","
      << cell(obs_value(p->summary, "R")) << "," << cell(obs_error(p->summary, "R")) << ","
      << (mf ? num(mf->T_rot / mf0->T_rot) : "") << "," << (mf ? num(mf->R) : "");
    rows.push_back({x, r.str()});
  }
  for (int i = 0; i <= 80; ++i) {
    const double x = std::pow(10.0, -4.0 + 4.0 * i / 80.0) * 0.999;
    const auto mf = mean_field_steady(scene, x);
    if (!mf) continue;
    rows.push_back({x, num(x) + ",,,,," + num(mf->T_rot / mf0->T_rot) + "," + num(mf->R)});
  }
  const std::string data = name + "_temperature_vs_r.csv";
  write_rows_by_x(
      dir, data,
      provenance_line(sweep) +
          "r,T_rot_over_T_rot_mf_r0,T_rot_over_T_rot_mf_r0_error,R,R_error,T_rot_over_T_"
          "rot_mf_r0_theory,R_theory",
      std::move(rows));
  std::ostringstream gp;
  gp << kStyle
     << "set offsets 0, 0, graph 0.06, graph 0.06\nset logscale x\nset format x '10^{%L}'\n"
     << "set xrange [5e-5:1.2]\nset xlabel 'r'\nset key top left\n"
     << "set multiplot layout 2,1\nset title '(a) T_{rot} / T_{rot}^{MF}(r = 0)'\n"
     << "set ylabel 'T_{rot} / T_{rot}^{MF}(0)'\nset logscale y\nset format y '%g'\nplot '" << data
     << "' skip 1 using 1:2:3 with yerrorbars ls 1 title 'simulation', '' skip 1 using 1:6 with "
        "lines ls 4 title 'mean field'\nunset logscale y\n"
     // R falls from about 3.5 to 1 only as r -> 1: the key goes bottom left, where no point is
     // (top left it hid the r = 1e-4 point).
     << "set title '(b) R = T_{rot}/T_{tr}'\nset ylabel 'R'\nset key bottom left\nplot '" << data
     << "' skip 1 using 1:4:5 with yerrorbars ls 1 title 'simulation', '' skip 1 using 1:7 with "
        "lines ls 4 title 'mean field'\n";
  return render_figure(dir, name,
                       "Fig. 2: T_rot normalised by the mean-field value at r = 0, and R, "
                       "against r at r_t = 1 (points: simulation ±1 standard error; lines: "
                       "mean field)",
                       data, gp.str(), 800, 800);
}

std::optional<Figure> paper_fig4(const std::string& dir, const analysis::Sweep& sweep,
                                 const std::string& name) {
  const auto pts = sorted_points(sweep, "collision.r_t");
  if (pts.empty()) return {};
  const Scene& scene = pts.front().second->summary.scene;
  std::vector<std::pair<double, std::string>> rows;
  for (const auto& [x, p] : pts) {
    const auto mf = mean_field_steady(p->summary.scene);
    rows.push_back({x, num(x) + "," + cell(obs_value(p->summary, "R")) + "," +
                           cell(obs_error(p->summary, "R")) + "," + (mf ? num(mf->R) : "")});
  }
  for (int i = 0; i <= 80; ++i) {
    const double x = std::min(1.0, -0.96 + 1.96 * i / 80.0);
    const auto mf = mean_field_steady(scene, std::nullopt, x);
    if (mf) rows.push_back({x, num(x) + ",,," + num(mf->R)});
  }
  const std::string data = name + "_R_vs_rt.csv";
  write_rows_by_x(dir, data, provenance_line(sweep) + "r_t,R,R_error,R_theory", std::move(rows));
  std::ostringstream gp;
  gp << kStyle << "set offsets 0, 0, graph 0.06, graph 0.06\nset logscale y\nset format y '%g'\n"
     << "set xrange [-1.02:1.02]\nset xlabel 'r_t'\n"
     << "set ylabel 'R = T_{rot}/T_{tr}'\nset title 'R against r_t at r = 0.1 (r_t = −1: no "
        "steady state)'\nplot '"
     << data
     << "' skip 1 using 1:2:3 with yerrorbars ls 1 title 'simulation', '' skip 1 using 1:4 with "
        "lines ls 4 title 'mean field'\n";
  return render_figure(dir, name,
                       "Fig. 4: R against r_t (points: simulation ±1 standard error; line: mean "
                       "field, which diverges as r_t → −1)",
                       data, gp.str(), 800, 520);
}

std::optional<Figure> cost_figure(const std::string& dir, const analysis::CostStudy& cost,
                                  std::span<const analysis::Summary> levels,
                                  const std::string& name) {
  if (cost.levels.size() < 2 || levels.size() != cost.levels.size()) return {};
  const std::vector<std::string> keys = {"T_rot", "R", "alpha_omega", "alpha_v"};
  std::ostringstream csv;
  csv << provenance_line(cost.version, cost.scene, levels.empty() ? 0 : levels.front().seed)
      << "cpu_s";
  for (const auto& k : keys) csv << "," << k << "_error";
  csv << ",replicas,sample\n";
  for (std::size_t i = 0; i < levels.size(); ++i) {
    const auto& l = cost.levels[i];
    csv << num(l.cpu_s);
    for (const auto& k : keys) csv << "," << cell(obs_error(levels[i], k), true);
    csv << "," << l.replicas << "," << json(l.sample).dump() << "\n";
  }
  const std::string data = name + ".csv";
  write_text_atomic(dir + "/" + data, csv.str());
  // The axes span the data (0.15 decade beyond it), not whole decades around it.
  double x_lo = INFINITY, x_hi = 0, y_lo = INFINITY, y_hi = 0;
  for (std::size_t i = 0; i < levels.size(); ++i) {
    const double x = cost.levels[i].cpu_s;
    if (!(x > 0) || !std::isfinite(x)) continue;
    x_lo = std::min(x_lo, x), x_hi = std::max(x_hi, x);
    for (const auto& k : keys)
      if (const auto e = obs_error(levels[i], k); e && *e > 0)
        y_lo = std::min(y_lo, *e), y_hi = std::max(y_hi, *e);
  }
  std::ostringstream gp;
  gp << kStyle << "set logscale xy\nset xlabel 'CPU seconds (simulation)'\n"
     << "set ylabel 'standard error'\nset key outside right\nset title 'Statistical error "
        "against cost (lines: fitted error ∝ cost^b)'\n";
  if (x_hi > 0 && y_hi > 0) {
    const double pad = std::pow(10.0, 0.15);
    gp << "set xrange [" << num(x_lo / pad) << ":" << num(x_hi * pad) << "]\nset yrange ["
       << num(y_lo / pad) << ":" << num(y_hi * pad) << "]\n";
    // Tics at 1, 2, 5 per decade: a range narrower than a decade still gets labels.
    std::string tics;
    for (int d = static_cast<int>(std::floor(std::log10(x_lo / pad)));
         d <= static_cast<int>(std::ceil(std::log10(x_hi * pad))); ++d)
      for (const double m : {1.0, 2.0, 5.0}) {
        const double t = m * std::pow(10.0, d);
        if (t >= x_lo / pad && t <= x_hi * pad) tics += (tics.empty() ? "" : ", ") + g_text(t, 3);
      }
    if (!tics.empty()) gp << "set xtics (" << tics << ")\n";
  }
  gp << "plot ";
  // Each series its own colour; labels in gnuplot's enhanced text (subscripts in braces).
  const std::vector<std::string> colours = {"#1f77b4", "#d62728", "#2ca02c", "#9467bd"};
  const std::map<std::string, std::string> labels = {
      {"T_rot", "T_{rot}"}, {"R", "R"}, {"alpha_omega", "α_{ω}"}, {"alpha_v", "α_{v}"}};
  for (std::size_t i = 0; i < keys.size(); ++i) {
    const std::string lc = " lc rgb '" + colours[i % colours.size()] + "'";
    gp << (i ? ", " : "") << "'" << data << "' skip 1 using 1:" << i + 2 << " with points pt "
       << 5 + 2 * i << " ps 1.1" << lc << " title " << gp_quote(labels.at(keys[i]));
    if (const auto it = cost.scaling.find(keys[i]); it != cost.scaling.end()) {
      gp << ", exp(" << num(it->second.log_prefactor) << ")*x**(" << num(it->second.exponent)
         << ") with lines lw 1.5" << lc << " dt " << i + 1 << " notitle";
    }
  }
  gp << "\n";
  return render_figure(dir, name,
                       "Standard error of T_rot, R, α_ω and α_v against CPU seconds, budgets "
                       "doubling (log–log; lines: least-squares power laws)",
                       data, gp.str(), 900, 520);
}

}  // namespace roughgas::reports
