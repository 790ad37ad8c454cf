// The figures of the reports: each writes one CSV (header line first, so gnuplot reads it with
// `skip 1` and any CSV reader takes it as is) and a gnuplot script beside it.
#include <algorithm>
#include <cmath>
#include <fstream>
#include <map>
#include <sstream>

#include "reports/report_parts.hpp"
#include "serial/bytes.hpp"

namespace roughgas::reports {

using nlohmann::json;

namespace {

std::string num(double x) {
  return g_text(x, 10);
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

std::optional<Figure> snapshot_figure(const std::string& dir, const std::string& xyz,
                                      const std::string& name, const std::string& caption) {
  std::ifstream in(xyz);
  if (!in) return {};
  std::string line;
  std::getline(in, line);
  std::getline(in, line);
  double L = 0;
  if (const auto p = line.find("Lattice=\""); p != std::string::npos)
    L = std::strtod(line.c_str() + p + 9, nullptr);
  if (!(L > 0)) return {};
  std::ostringstream csv;
  csv << "x,y,radius,omega_z\n";
  double s2 = 0;
  std::size_t n = 0;
  while (std::getline(in, line)) {
    std::istringstream ls(line);
    std::string sp;
    double x, y, z, vx, vy, vz, rad, om;
    if (!(ls >> sp >> x >> y >> z >> vx >> vy >> vz >> rad >> om)) continue;
    csv << num(x) << "," << num(y) << "," << num(rad) << "," << num(om) << "\n";
    s2 += om * om;
    ++n;
  }
  if (n == 0) return {};
  const std::string data = name + "_snapshot.csv";
  write_text_atomic(dir + "/" + data, csv.str());
  // Colour range ±2.5 sigma_omega, symmetric so zero spin is the middle of the palette.
  const double cb = std::max(1e-12, 2.5 * std::sqrt(s2 / n));
  std::ostringstream gp;
  gp << kStyle << "set offsets 0, 0, 0, 0\nunset key\nset size ratio -1\nset xrange [0:" << num(L)
     << "]\nset yrange [0:" << num(L)
     << "]\nset xlabel 'x / a'\nset ylabel 'y / a'\nset cblabel 'ω_z'\n"
     << "set palette defined (0 '#3b4cc0', 1 '#dddddd', 2 '#b40426')\n"
     << "set cbrange [" << num(-cb) << ":" << num(cb) << "]\nset title "
     << gp_quote("N = " + std::to_string(n) + ", disks to scale, coloured by spin") << "\n"
     << "plot '" << data
     << "' skip 1 using 1:2:3:4 with circles lc palette fs solid 0.9 noborder notitle\n";
  return render_figure(dir, name, caption, data, gp.str(), 760, 700);
}

std::optional<Figure> distributions_figure(const std::string& dir, const analysis::Summary& summary,
                                           const std::string& histograms_csv,
                                           const std::string& name, const std::string& caption) {
  std::ifstream in(histograms_csv);
  if (!in) return {};
  struct Bin {
    double lo, hi, count, density;
  };
  std::map<std::string, std::vector<Bin>> h;
  std::map<std::string, double> totals;
  std::string line;
  bool header = false;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    if (!header) {
      header = true;
      continue;
    }
    std::stringstream ls(line);
    std::string q, lo, hi, c, d;
    std::getline(ls, q, ',');
    std::getline(ls, lo, ',');
    std::getline(ls, hi, ',');
    std::getline(ls, c, ',');
    std::getline(ls, d, ',');
    if (lo.find("inf") != std::string::npos || hi.find("inf") != std::string::npos) continue;
    h[q].push_back({std::stod(lo), std::stod(hi), std::stod(c), std::stod(d)});
  }
  if (h.empty()) return {};
  const auto fit = [&](const std::string& q, double x) -> std::optional<double> {
    const auto it = summary.fits.find(q);
    if (it == summary.fits.end() || !it->second.fit.converged) return {};
    const auto& f = it->second.fit;
    return f.A * std::exp(-f.B * std::pow(std::abs(x), f.alpha));
  };
  const std::vector<std::string> qs = {"omega", "v"};
  std::size_t nb = 0;
  for (const auto& q : qs)
    if (h.count(q)) nb = std::max(nb, h[q].size());
  std::ostringstream csv;
  csv << "x,omega_density,omega_error,omega_fit,v_density,v_error,v_fit,gaussian\n";
  const auto& ref = h.count("omega") ? h["omega"] : h["v"];
  for (std::size_t i = 0; i < nb && i < ref.size(); ++i) {
    const double x = 0.5 * (ref[i].lo + ref[i].hi);
    csv << num(x);
    for (const auto& q : qs) {
      if (h.count(q) && i < h[q].size() && h[q][i].count > 0) {
        const auto& b = h[q][i];
        csv << "," << num(b.density) << "," << num(b.density / std::sqrt(b.count));
      } else {
        csv << ",,";
      }
      csv << "," << (h.count(q) ? cell(fit(q, x), true) : "");
    }
    csv << "," << num(std::exp(-0.5 * x * x) / std::sqrt(2 * M_PI)) << "\n";
  }
  const std::string data = name + "_distributions.csv";
  write_text_atomic(dir + "/" + data, csv.str());
  std::ostringstream gp;
  gp << kStyle
     << "set offsets 0, 0, 0, 0\nset logscale y\nset format y '10^{%L}'\nset yrange [1e-7:1]\n"
     << "set multiplot layout 1," << (h.size() > 1 ? 2 : 1) << "\n";
  int col = 2;
  for (const auto& q : qs) {
    if (h.count(q)) {
      const std::string a = obs_text(summary, "alpha_" + q);
      const std::string sym = q == "omega" ? "ω" : "v";
      gp << "set title " << gp_quote(q == "omega" ? "(a) spin ω_z" : "(b) velocity components")
         << "\nset xlabel " << gp_quote("(" + sym + " − ⟨" + sym + "⟩)/σ") << "\n"
         << "set ylabel 'probability density'\n"
         << "plot '" << data << "' skip 1 using 1:" << col << ":" << col + 1
         << " with yerrorbars ls 1 title 'simulation', '' skip 1 using 1:" << col + 2
         << " with lines ls 2 dt 2 title " << gp_quote("fit, α = " + a)
         << ", '' skip 1 using 1:8 with lines ls 4 dt 1 lc rgb '#000000' title 'Gaussian "
            "(Maxwellian)'\n";
    }
    col += 3;
  }
  return render_figure(dir, name, caption, data, gp.str(), 1100, 500);
}

std::optional<Figure> sweep_figure(const std::string& dir, const analysis::Sweep& sweep,
                                   const std::string& name) {
  if (sweep.vary.size() != 1 || sweep.vary[0].empty()) return {};
  const std::string key = sweep.vary[0][0];
  const auto pts = sorted_points(sweep, key);
  if (pts.size() < 2) return {};
  std::ostringstream csv;
  csv << key << ",T_tr,T_tr_error,T_rot,T_rot_error,R,R_error,T_tr_mf,T_rot_mf,R_mf\n";
  std::vector<double> xs;
  for (const auto& [x, p] : pts) {
    xs.push_back(x);
    csv << num(x);
    for (const char* k : {"T_tr", "T_rot", "R"})
      csv << "," << cell(obs_value(p->summary, k)) << "," << cell(obs_error(p->summary, k));
    for (const char* k : {"T_tr", "T_rot", "R"})
      csv << "," << cell(theory_number(p->summary.theory, k));
    csv << "\n";
  }
  const std::string data = name + ".csv";
  write_text_atomic(dir + "/" + data, csv.str());
  std::ostringstream gp;
  gp << kStyle << "set key below\n"
     << (wants_log(xs) ? "set logscale x\n" : "") << "set xlabel " << gp_quote(key)
     << "\nset multiplot layout 1,2\nset title '(a) temperatures'\nset ylabel 'T / T_0'\n"
     << "plot '" << data << "' skip 1 using 1:4:5 with yerrorbars ls 1 title 'T_{rot}', '' "
     << "skip 1 using 1:9 with lines ls 1 dt 2 title 'T_{rot} MF', '' skip 1 using 1:2:3 with "
        "yerrorbars ls 2 title 'T_{tr}', '' skip 1 using 1:8 with lines ls 2 dt 2 title 'T_{tr} "
        "MF'\n"
     << "set title '(b) R = T_{rot}/T_{tr}'\nset ylabel 'R'\nplot '" << data
     << "' skip 1 using 1:6:7 with yerrorbars ls 1 title 'simulation', '' skip 1 using 1:10 with "
        "lines ls 4 title 'mean field'\n";
  return render_figure(dir, name,
                       "R and temperatures against " + key +
                           " (points: simulation, ±1 standard error; lines: mean field)",
                       data, gp.str(), 1100, 480);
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
  csv << "f_dr,T_rot,T_rot_error,T_tr,T_tr_error,R,R_error,T_rot_mf,T_tr_mf,R_mf,"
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
  return render_figure(
      dir, name,
      "Driving-frequency check: T_rot, T_tr and R against f_dr at fixed H_dr (±1 standard "
      "error; dashed: mean field, which does not depend on f_dr)",
      data, gp.str(), 1300, 450);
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
  write_rows_by_x(dir, data,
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
     << "set title '(b) R = T_{rot}/T_{tr}'\nset ylabel 'R'\nplot '" << data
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
  write_rows_by_x(dir, data, "r_t,R,R_error,R_theory", std::move(rows));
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

std::optional<Figure> cost_figure(const std::string& dir, const json& cost,
                                  std::span<const analysis::Summary> levels,
                                  const std::string& name) {
  if (!cost.contains("levels") || cost["levels"].size() < 2 ||
      levels.size() != cost["levels"].size())
    return {};
  const std::vector<std::string> keys = {"T_rot", "R", "alpha_omega", "alpha_v"};
  std::ostringstream csv;
  csv << "cpu_s";
  for (const auto& k : keys) csv << "," << k << "_error";
  csv << ",replicas,sample\n";
  for (std::size_t i = 0; i < levels.size(); ++i) {
    const auto& l = cost["levels"][i];
    csv << num(l["cpu_s"].get<double>());
    for (const auto& k : keys) csv << "," << cell(obs_error(levels[i], k), true);
    csv << "," << l["replicas"].dump() << "," << l["sample"].dump() << "\n";
  }
  const std::string data = name + ".csv";
  write_text_atomic(dir + "/" + data, csv.str());
  std::ostringstream gp;
  gp << kStyle << "set logscale xy\nset xlabel 'CPU seconds (simulation)'\n"
     << "set ylabel 'standard error'\nset key outside right\nset title 'Statistical error "
        "against cost (lines: fitted error ∝ cost^b)'\nplot ";
  for (std::size_t i = 0; i < keys.size(); ++i) {
    gp << (i ? ", " : "") << "'" << data << "' skip 1 using 1:" << i + 2 << " with points ls "
       << (i % 3) + 1 << " pt " << 5 + 2 * i << " title " << gp_quote(keys[i]);
    const auto& sc = cost["scaling"];
    if (sc.contains(keys[i]) && sc[keys[i]].contains("exponent")) {
      gp << ", exp(" << num(sc[keys[i]]["log_prefactor"].get<double>()) << ")*x**("
         << num(sc[keys[i]]["exponent"].get<double>()) << ") with lines ls " << (i % 3) + 1
         << " dt " << i + 1 << " notitle";
    }
  }
  gp << "\n";
  return render_figure(dir, name,
                       "Standard error of T_rot, R, α_ω and α_v against CPU seconds, budgets "
                       "doubling (log–log; lines: least-squares power laws)",
                       data, gp.str(), 900, 520);
}

}  // namespace roughgas::reports
