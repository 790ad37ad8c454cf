#include "reports/structure_figures.hpp"

#include <cmath>
#include <fstream>
#include <sstream>
#include <vector>

#include "reports/gnuplot.hpp"
#include "reports/process.hpp"
#include "reports/report_parts.hpp"
#include "serial/bytes.hpp"
#include "structure/trajectory.hpp"

namespace roughgas::reports {

namespace {

struct Panel {
  const char* curve;
  const char* title;
  bool logx = false, logy = false;
  const char* xlabel = "";  // short axis labels (the CSV's first line says them in full)
  const char* ylabel = "";
};
// The panels of the structure figure, in order.
constexpr Panel kPanels[] = {
    {"g_r", "(a) pair correlation g(r)", false, false, "r / a", "g(r)"},
    {"S_k", "(b) structure factor S(k)", true, true, "k a", "S(k)"},
    {"number_fluctuations", "(c) number fluctuations var(n)/<n>", true, false, "l / (2a)",
     "var(n) / <n>"},
    {"cluster_sizes", "(d) contact clusters (gap < 0.1a) per snapshot", true, true, "size s",
     "clusters per snapshot"},
    {"u_n", "(e) pre-collision normal velocity u_n/sqrt(T_tr)", false, true, "u_n / sqrt(T_tr)",
     "density"},
    {"C_L", "(f) velocity correlations: longitudinal", false, false, "r / a", "C_L(r)"},
    {"C_T", "(g) velocity correlations: transverse", false, false, "r / a", "C_T(r)"},
    {"C_omega", "(h) spin correlation", false, false, "r / a", "C_ω(r)"},
    {"vacf", "(i) velocity autocorrelation", false, false, "lag τ", "<v(0)·v(τ)> / 2"},
    {"spin_acf", "(j) spin autocorrelation", false, false, "lag τ", "<ω(0) ω(τ)>"},
    {"msd", "(k) mean squared displacement", true, true, "lag t", "MSD / a²"},
};

std::string num(double x) {
  return std::isfinite(x) ? g_text(x, 10) : "";
}

std::string curve_csv(const analysis::Curve& c) {
  std::ostringstream o;
  o << "# x: " << c.x << "; y: " << c.y << "; " << c.method;
  if (!c.theory.empty()) o << "; theory: " << c.theory_label;
  o << "\nx,y,error,theory\n";
  for (std::size_t k = 0; k < c.points.size(); ++k) {
    const auto& p = c.points[k];
    o << num(p.x) << ',' << num(p.y) << ',' << num(p.error) << ','
      << (k < c.theory.size() ? num(c.theory[k]) : "") << '\n';
  }
  return o.str();
}

// Curves with more points than this are drawn as a line in a ±1 standard error band: as
// points with error bars they merge into a pale smear (g(r) has 400 bins).
constexpr std::size_t kMaxPointsAsMarkers = 40;

// Keys below each panel: inside, they covered the curves.
constexpr const char* kKey = "set key below horizontal maxrows 2 font ',10'\n";

// Points with y > 0 only where a log axis needs it (gnuplot skips empty cells and 1/0).
std::string panel_plot(const Panel& p, const std::vector<std::string>& files,
                       const std::vector<std::string>& labels, bool theory, bool dense) {
  std::ostringstream gp;
  gp << "set title " << gp_quote(p.title) << "\n"
     << "set xlabel " << gp_quote(p.xlabel) << "\nset ylabel " << gp_quote(p.ylabel) << "\n"
     << (p.logx ? "set logscale x\n" : "unset logscale x\n")
     << (p.logy ? "set logscale y\n" : "unset logscale y\n") << "plot ";
  static const char* colours[] = {"#1f77b4", "#d62728", "#2ca02c", "#9467bd"};
  const std::string y = p.logy ? "($2 > 0 ? $2 : 1/0)" : "2";
  for (std::size_t i = 0; i < files.size(); ++i) {
    const std::string colour = colours[i % 4], data = "'" + files[i] + "' skip 2 using 1:";
    if (i) gp << ", ";
    if (dense) {
      const std::string lo = p.logy ? "($2 > $3 ? $2 - $3 : 1/0)" : "($2 - $3)";
      gp << data << lo << ":($2 + $3) with filledcurves fc rgb '" << colour
         << "' fs transparent solid 0.25 noborder notitle, " << data << y
         << " with lines lw 1.5 lc rgb '" << colour << "' title " << gp_quote(labels[i]);
    } else {
      gp << data << y << ":3 with yerrorbars pt 7 ps 0.5 lc rgb '" << colour << "' title "
         << gp_quote(labels[i]);
    }
  }
  if (theory)
    gp << ", '" << files[0] << "' skip 2 using 1:4 with lines dt 2 lc rgb 'black' title 'theory'";
  gp << "\n";
  return gp.str();
}

// The panels' plot commands as one figure: a grid of at most 3 columns, each key below its
// panel.
Figure panel_figure(const std::string& dir, const std::string& name, const std::string& caption,
                    const std::string& csv, const std::string& plots, int panels) {
  const int cols = panels >= 3 ? 3 : panels, rows = (panels + cols - 1) / cols;
  return render_figure(dir, name, caption, csv,
                       "set multiplot layout " + std::to_string(rows) + "," + std::to_string(cols) +
                           "\n" + kKey + plots + "unset multiplot\n",
                       420 * cols, 360 * rows);
}

}  // namespace

std::string structure_section(const std::string& dir, const analysis::Summary& s) {
  if (!s.structure || s.structure->curves.empty()) return "";
  const auto& st = *s.structure;
  std::ostringstream md, gp;
  md << "## Structure and dynamics\n\n"
     << "Curves over the snapshots of every replica (each point ±1 standard error; dashed: the "
        "theory named in each CSV's first line). Data: ";
  int panels = 0;
  for (const auto& p : kPanels) {
    const auto it = st.curves.find(p.curve);
    if (it == st.curves.end() || it->second.points.empty()) continue;
    const std::string file = std::string("structure_") + p.curve + ".csv";
    write_text_atomic(dir + "/" + file, curve_csv(it->second));
    md << (panels ? ", " : "") << "[" << file << "](" << file << ")";
    gp << panel_plot(p, {file}, {s.scene.name.empty() ? "this run" : s.scene.name},
                     !it->second.theory.empty(), it->second.points.size() > kMaxPointsAsMarkers);
    ++panels;
  }
  md << ".\n\n";
  if (panels > 0) {
    md << figure_markdown(panel_figure(dir, "fig_structure",
                                       "Structure and dynamics of the gas (±1 standard error)",
                                       "structure_g_r.csv", gp.str(), panels));
  }
  Table t{{"quantity", "value", "reference"}, {}};
  const auto row = [&](const char* key, const std::string& what, const std::string& reference) {
    if (s.find(key)) t.rows.push_back({what + " (" + key + ")", obs_text(s, key), reference});
  };
  const auto& ref = st.reference;
  const auto refv = [](const std::optional<double>& v) {
    return v ? fmt(*v, 5) : std::string("—");
  };
  const bool cs = ref.g_contact_carnahan_starling.has_value();  // 3D: spheres
  const std::string g_eq = cs ? "g_CS" : "g_H";
  row("g_contact", "g at contact",
      cs ? "Carnahan–Starling " + refv(ref.g_contact_carnahan_starling)
         : "Henderson " + refv(ref.g_contact_henderson));
  row("S_k_min", "S(k = 2π/L)", "equilibrium disks S(0) = " + refv(ref.S0_henderson));
  row("number_fluctuations_largest", "var(n)/⟨n⟩, l = L/2",
      "S(0)(1 − 1/4) = " +
          (ref.S0_henderson ? fmt(0.75 * *ref.S0_henderson, 4) : std::string("—")));
  row("cluster_mean_size", "mean contact-cluster size Σs²/N", "—");
  row("cluster_largest_fraction", "largest cluster / N", "—");
  row("un_mean_ratio", "⟨u_n⟩ / √(π T_tr)", "molecular chaos: 1");
  row("un2_ratio", "⟨u_n²⟩ / 4T_tr (dissipation per collision vs mean field)", "1");
  row("collision_excess", "collision rate / Enskog(" + g_eq + ", T_tr)", "1");
  row("collision_excess_g", "g_contact / " + g_eq, "1");
  row("collision_excess_velocity", "collision rate / Enskog(measured g, T_tr)", "1");
  row("C_L_contact", "longitudinal velocity correlation at contact", "−1/(N−1)");
  row("C_T_contact", "transverse velocity correlation at contact", "−1/(N−1)");
  row("C_omega_contact", "spin correlation at contact", "—");
  row("vacf_0", "VACF(0)", "T_tr/M = " + obs_text(s, "T_tr"));
  row("vacf_decay_rate", "VACF initial decay rate",
      "elastic smooth: the collision rate " + obs_text(s, "collision_rate"));
  row("spin_decorrelation_time", "spin decorrelation time (1/e)", "—");
  row("msd_ballistic_ratio", "MSD / 2T_tr t² at t = τ_free/64",
      "elastic smooth, first order: 1 − 1/192");
  row("D_self", "self-diffusion coefficient D (MSD = 4Dt)",
      "first-order Enskog " + refv(ref.D_enskog));
  row("D_self_ratio", "D / first-order Enskog", "1 (2D tails: a few % above)");
  if (!t.rows.empty()) md << markdown_table(t) << "\n";
  return md.str();
}

std::string structure_comparison(const std::string& dir, const std::string& prefix,
                                 std::span<const analysis::Summary> runs,
                                 std::span<const std::string> labels) {
  std::ostringstream md, gp;
  int panels = 0;
  for (const auto& p : kPanels) {
    std::vector<std::string> files, names;
    bool theory = false, dense = false;
    for (std::size_t i = 0; i < runs.size(); ++i) {
      if (!runs[i].structure) continue;
      const auto it = runs[i].structure->curves.find(p.curve);
      if (it == runs[i].structure->curves.end() || it->second.points.empty()) continue;
      const std::string file = prefix + "structure_" + std::to_string(i) + "_" + p.curve + ".csv";
      write_text_atomic(dir + "/" + file, curve_csv(it->second));
      if (files.empty()) theory = !it->second.theory.empty();
      dense = dense || it->second.points.size() > kMaxPointsAsMarkers;
      files.push_back(file);
      names.push_back(labels[i]);
    }
    if (files.empty()) continue;
    gp << panel_plot(p, files, names, theory, dense);
    ++panels;
  }
  if (panels == 0) return "";
  md << figure_markdown(panel_figure(
      dir, prefix + "fig_structure_compare",
      "The runs side by side (±1 standard error; dashed: the theory of the first run's CSV)",
      prefix + "structure_0_g_r.csv", gp.str(), panels));
  Table t;
  t.header.push_back("quantity");
  for (const auto& l : labels) t.header.push_back(l);
  for (const char* key :
       {"T_tr", "collision_rate", "collision_excess", "g_contact", "collision_excess_g",
        "collision_excess_velocity", "un_mean_ratio", "un2_ratio", "S_k_min",
        "number_fluctuations_largest", "cluster_mean_size", "cluster_largest_fraction",
        "C_L_contact", "C_T_contact", "C_omega_contact", "vacf_decay_rate",
        "spin_decorrelation_time", "D_self", "D_self_ratio"}) {
    std::vector<std::string> r{key};
    bool any = false;
    for (const auto& s : runs) {
      r.push_back(obs_text(s, key));
      any = any || s.find(key);
    }
    if (any) t.rows.push_back(std::move(r));
  }
  md << markdown_table(t) << "\n";
  return md.str();
}

void write_trajectories(const std::string& dir, std::span<const ReplicaResult> results) {
  for (const auto& r : results) {
    if (!r.structure.trajectory || r.structure.trajectory->frames().empty()) continue;
    // Streamed frame by frame into a temporary (the text is ~60 bytes per disk and frame, far
    // more than the frames themselves), polling the stop flag: a signal removes the
    // temporary, so no half-written trajectory is ever left under the final name.
    const std::string path = dir + "/trajectory-" + std::to_string(r.index) + ".xyz";
    const std::string temp = make_temp_file(path);
    const auto& frames = r.structure.trajectory->frames();
    {
      std::ofstream o(temp, std::ios::binary | std::ios::trunc);
      for (std::size_t k = 0; o && k < frames.size(); ++k) {
        if (tool_interrupt_requested()) {
          o.close();
          discard_temp_file(temp);
          throw ToolInterrupted("interrupted while writing " + path);
        }
        structure::write_extended_xyz(o, std::span(frames).subspan(k, 1));
      }
      o.flush();
      if (!o) {
        o.close();
        discard_temp_file(temp);
        throw std::runtime_error("cannot write " + path);
      }
    }
    commit_temp_file(temp, path);
  }
}

}  // namespace roughgas::reports
