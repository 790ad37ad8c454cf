#include "reports/theory_table.hpp"

#include <sstream>

#include "analysis/version.hpp"
#include "reports/report_parts.hpp"
#include "reports/summary_json.hpp"
#include "serial/bytes.hpp"

namespace roughgas::reports {

using nlohmann::json;

std::string theory_csv(const TheoryTable& t) {
  std::ostringstream o;
  o << provenance_line(::roughgas::version(), t.scene_name, t.seed);
  std::vector<std::string> keys;
  for (const auto& axis : t.vary) keys.insert(keys.end(), axis.begin(), axis.end());
  for (const auto& k : keys) o << k << ",";
  o << "steady_state,T_tr,T_rot,R,collision_rate,R_cooling,tau_cooling,eta,A,B,C,G,Gamma\n";
  const auto num = [](double x) { return g_text(x, 17); };
  for (const auto& p : t.points) {
    for (const auto& k : keys) {
      std::string v;
      for (const auto& [key, value] : p.values)
        if (key == k) v = value;
      o << v << ",";
    }
    const auto& pr = p.theory.prediction;
    const auto& s = pr.steady;
    o << (s.exists ? "exists" : "none") << ",";
    if (s.exists)
      o << num(s.T_tr) << "," << num(s.T_rot) << "," << num(s.R) << "," << num(s.collision_rate);
    else
      o << ",,,";
    const auto& c = pr.cooling;
    o << "," << (c.exists && c.R ? num(*c.R) : "") << "," << (c.exists ? num(c.tau) : "");
    for (double x : {pr.c.eta, pr.c.A, pr.c.B, pr.c.C, pr.c.G, pr.c.Gamma}) o << "," << num(x);
    o << "\n";
  }
  return o.str();
}

json theory_table_json(const TheoryTable& t) {
  json points = json::array();
  for (const auto& p : t.points) {
    json values = json::object();
    for (const auto& [k, v] : p.values) values[k] = v;
    points.push_back({{"point", values}, {"theory", theory_json(p.theory)}});
  }
  return {{"version", ::roughgas::version()},
          {"scene", t.scene_path},
          {"vary", t.vary},
          {"points", points}};
}

void write_theory_table(const std::string& dir, const TheoryTable& t) {
  write_text_atomic(dir + "/theory.csv", theory_csv(t));
  write_text_atomic(dir + "/theory.json", theory_table_json(t).dump(2) + "\n");
}

}  // namespace roughgas::reports
