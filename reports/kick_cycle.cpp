#include "reports/kick_cycle.hpp"

#include <cmath>
#include <sstream>

#include "reports/gnuplot.hpp"
#include "serial/bytes.hpp"

namespace roughgas::reports {

namespace {

std::string num(std::optional<double> x) {
  return x && std::isfinite(*x) ? g_text(*x, 10) : "";
}

}  // namespace

bool kick_cycle_shown(const analysis::Summary& s) {
  if (!s.kick_cycle || s.kick_cycle->bins.empty()) return false;
  const auto& k = *s.kick_cycle;
  return k.collision_rate > 0 && k.f_dr < kKickCycleShownBelow * k.collision_rate;
}

Table kick_cycle_table(const analysis::KickCycle& kc) {
  Table t;
  t.header = {"phase", "snapshots", "T_tr", "T_rot", "K_ω"};
  for (const auto& b : kc.bins)
    t.rows.push_back({fmt(b.phase.lo, 3) + "–" + fmt(b.phase.hi, 3), std::to_string(b.snapshots),
                      b.T_tr.text, b.T_rot.text, b.K_omega.text});
  return t;
}

std::string kick_cycle_section(const std::string& dir, const analysis::Summary& s,
                               const std::string& name) {
  if (!kick_cycle_shown(s)) return "";
  const auto& kc = *s.kick_cycle;
  const auto tr = obs_value(s, "T_tr"), rot = obs_value(s, "T_rot");
  std::ostringstream csv;
  csv << "# kick cycle: " << kc.method << "; T_tr_time, T_rot_time: the exact time averages\n"
      << "phase,T_tr,T_tr_error,T_rot,T_rot_error,K_omega,K_omega_error,T_tr_time,T_rot_time\n";
  for (const auto& b : kc.bins)
    csv << num(0.5 * (b.phase.lo + b.phase.hi)) << ',' << num(b.T_tr.value) << ','
        << num(b.T_tr.error) << ',' << num(b.T_rot.value) << ',' << num(b.T_rot.error) << ','
        << num(b.K_omega.value) << ',' << num(b.K_omega.error) << ',' << num(tr) << ',' << num(rot)
        << '\n';
  write_text_atomic(dir + "/kick_cycle.csv", csv.str());

  // Three panels with common margins; every setting is made here, since the body is drawn
  // twice (SVG, then PNG) in one gnuplot session.
  const std::string sim = "with yerrorlines pt 7 ps 0.8 lw 1.5 lc rgb ";
  std::ostringstream gp;
  gp << "set grid lc rgb '#dddddd'\nset key inside top right box opaque\nset xrange [0:1]\n"
     << "set lmargin 10\nset rmargin 3\nunset xlabel\nset format x ''\n"
     << "set multiplot layout 3,1\n"
     << "set ylabel 'T_{rot}'\nplot 'kick_cycle.csv' skip 2 using 1:4:5 " << sim
     << "'#d62728' title 'snapshots', '' skip 2 using 1:9 with lines dt 2 lw 1.5 lc rgb "
        "'#555555' title 'time average'\n"
     << "set ylabel 'T_{tr}'\nplot 'kick_cycle.csv' skip 2 using 1:2:3 " << sim
     << "'#1f77b4' title 'snapshots', '' skip 2 using 1:8 with lines dt 2 lw 1.5 lc rgb "
        "'#555555' title 'time average'\n"
     << "set format x '%g'\nset xlabel 'phase within the kick interval (t f_{dr} mod 1)'\n"
     << "set key top left\nset ylabel 'K_{/Symbol w}'\nplot 'kick_cycle.csv' skip 2 using 1:6:7 "
     << sim << "'#2ca02c' title 'snapshots'\n"
     << "unset multiplot\nunset xlabel\nset format x '%g'\n";
  std::ostringstream cap;
  cap << "Kick cycle at f_dr = " << fmt(kc.f_dr, 3) << " (" << fmt(kc.f_dr / kc.collision_rate, 2)
      << " collision rates): snapshot T_rot, T_tr (dashed: exact time averages) and spin "
         "kurtosis K_ω against the phase within the kick interval, ±1 standard error over "
         "replicas";
  const Figure f = render_figure(dir, name, cap.str(), "kick_cycle.csv", gp.str(), 800, 820);

  std::ostringstream md;
  md << "## Kick cycle\n\n"
     << "Kicks are less frequent than " << fmt(kKickCycleShownBelow, 2)
     << " times the collision rate here (f_dr = " << fmt(kc.f_dr, 3)
     << ", collision rate Ω = " << fmt(kc.collision_rate, 3)
     << " per particle), so each kick draws a sawtooth in T_rot. The T_tr, T_rot and R above "
        "are exact time averages; the distributions and kurtoses come from snapshots at "
        "stratified random instants, uniform over this cycle. Per phase bin (t f_dr mod 1; 0 is "
        "right after a kick): the mean over replicas of each replica's bin mean of the "
        "snapshots' T_tr and T_rot, and of its bin kurtosis K_ω of the snapshot-scaled spins; "
        "errors from the spread of replicas.\n\n"
     << markdown_table(kick_cycle_table(kc)) << "\n"
     << figure_markdown(f);
  return md.str();
}

}  // namespace roughgas::reports
