#include "reports/report.hpp"

#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>
#include <stdexcept>

#include "ensemble/bytes.hpp"

namespace roughgas::reports {

using nlohmann::json;
namespace fs = std::filesystem;

namespace {

json read_json(const std::string& path) {
  std::ifstream f(path);
  if (!f) throw std::runtime_error("cannot read " + path);
  return json::parse(f);
}

std::string observables_table(const json& summary) {
  std::ostringstream o;
  o << "| observable | value | theory (mean field) | how obtained |\n|---|---|---|---|\n";
  const auto& th = summary["theory"];
  for (const auto& [k, v] : summary["observables"].items()) {
    std::string theory = "";
    if (th.value("exists", false) && th.contains(k)) {
      char buf[64];
      std::snprintf(buf, sizeof buf, "%.6g", th[k].get<double>());
      theory = buf;
    }
    o << "| " << k << " | " << v.value("text", "") << " | " << theory << " | "
      << v.value("method", "") << " |\n";
  }
  return o.str();
}

}  // namespace

std::string sweep_csv(const json& sweep) {
  std::ostringstream o;
  o << "# roughgas " << sweep.value("version", "") << "; sweep of " << sweep.value("scene", "")
    << "\n";
  std::vector<std::string> keys;
  std::set<std::string> obs;
  for (const auto& p : sweep["points"]) {
    for (const auto& [k, v] : p["point"].items())
      if (std::find(keys.begin(), keys.end(), k) == keys.end()) keys.push_back(k);
    for (const auto& [k, v] : p["observables"].items()) obs.insert(k);
  }
  for (const auto& k : keys) o << k << ",";
  for (const auto& k : obs) o << k << "," << k << "_error,";
  o << "steady_state\n";
  for (const auto& p : sweep["points"]) {
    for (const auto& k : keys) o << p["point"].value(k, "") << ",";
    for (const auto& k : obs) {
      if (p["observables"].contains(k)) {
        const auto& v = p["observables"][k];
        o << v.value("value", 0.0) << ",";
        if (v.contains("error")) o << v["error"].get<double>();
        o << ",";
      } else {
        o << ",,";
      }
    }
    o << (p["steady_state"]["reached"].get<bool>() ? "reached" : "not reached") << "\n";
  }
  return o.str();
}

void write_report(const std::string& dir) {
  std::ostringstream md;
  if (fs::exists(dir + "/summary.json")) {
    const json s = read_json(dir + "/summary.json");
    md << "# roughgas report: " << s["scene"].value("name", dir) << "\n\n";
    md << "Replicas: " << s["replicas"] << ", seed " << s["seed"] << ", version "
       << s["version"].get<std::string>() << ".\n\n";
    md << "Steady state: " << (s["steady_state"]["reached"].get<bool>() ? "reached" : "not reached")
       << " — " << s["steady_state"]["detail"].get<std::string>() << "\n\n";
    md << observables_table(s) << "\n";
  } else {
    const json sw = read_json(dir + "/sweep.json");
    md << "# roughgas sweep report: " << sw.value("scene", "") << "\n\n";
    for (const auto& p : sw["points"]) {
      md << "## " << p["point"].dump() << "\n\n" << observables_table(p) << "\n";
    }
  }
  write_text_atomic(dir + "/report.md", md.str());
}

}  // namespace roughgas::reports
