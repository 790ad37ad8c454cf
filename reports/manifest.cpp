// The manifest: where the numbers of a report come from (code version, build, libraries,
// scene, seeds, ensemble sizes, methods, cost).
#include <gsl/gsl_version.h>
#include <nlopt.h>

#include <Eigen/Core>
#include <set>
#include <sstream>
#include <thread>

#include "analysis/version.hpp"
#include "reports/report_parts.hpp"
#include "serial/bytes.hpp"

#if __has_include(<boost/version.hpp>)
#include <boost/version.hpp>
#endif
#if __has_include(<toml++/impl/version.h>)
#include <toml++/impl/version.h>
#endif

namespace roughgas::reports {

using nlohmann::json;

namespace {

std::string compiler() {
#if defined(__clang__)
  return std::string("Clang ") + __clang_version__;
#elif defined(__GNUC__)
  return std::string("GCC ") + __VERSION__;
#else
  return "unknown compiler";
#endif
}

// The exact flags come from CMake when it passes them (ROUGHGAS_CXX_FLAGS); otherwise what the
// predefined macros reveal about this translation unit's flags.
std::string flags() {
#ifdef ROUGHGAS_CXX_FLAGS
  return ROUGHGAS_CXX_FLAGS;
#else
  std::string f = "from predefined macros:";
#ifdef __OPTIMIZE__
  f += " -O2 or higher";
#else
  f += " -O0";
#endif
#ifdef NDEBUG
  f += " -DNDEBUG";
#endif
#ifdef __FAST_MATH__
  f += " -ffast-math";
#endif
#ifdef __AVX2__
  f += " AVX2";
#endif
#ifdef __SANITIZE_ADDRESS__
  f += " -fsanitize=address";
#endif
  f += " -std=c++" + std::to_string(__cplusplus / 100 % 100);
  return f;
#endif
}

std::string build_type() {
#ifdef ROUGHGAS_BUILD_TYPE
  return ROUGHGAS_BUILD_TYPE;
#elif defined(NDEBUG)
  return "Release-like (NDEBUG)";
#else
  return "Debug-like (assertions on)";
#endif
}

json libraries() {
  json l;
  l["nlohmann_json"] = std::to_string(NLOHMANN_JSON_VERSION_MAJOR) + "." +
                       std::to_string(NLOHMANN_JSON_VERSION_MINOR) + "." +
                       std::to_string(NLOHMANN_JSON_VERSION_PATCH);
  l["GSL"] = GSL_VERSION;
  l["Eigen"] = std::to_string(EIGEN_WORLD_VERSION) + "." + std::to_string(EIGEN_MAJOR_VERSION) +
               "." + std::to_string(EIGEN_MINOR_VERSION);
  int a = 0, b = 0, c = 0;
  nlopt_version(&a, &b, &c);
  l["NLopt"] = std::to_string(a) + "." + std::to_string(b) + "." + std::to_string(c);
#ifdef BOOST_LIB_VERSION
  l["Boost"] = BOOST_LIB_VERSION;
#endif
#ifdef TOML_LIB_MAJOR
  l["tomlplusplus"] = std::to_string(TOML_LIB_MAJOR) + "." + std::to_string(TOML_LIB_MINOR) + "." +
                      std::to_string(TOML_LIB_PATCH);
#endif
  // "gnuplot 5.4 patchlevel 4" -> "5.4 patchlevel 4": the key names the tool already.
  const auto version_only = [](std::string v, const std::string& tool) {
    if (v.empty()) return std::string("not found");
    if (v.rfind(tool + " ", 0) == 0) v.erase(0, tool.size() + 1);
    return v;
  };
  l["gnuplot"] = version_only(gnuplot_version(), "gnuplot");
  l["pandoc"] = version_only(pandoc_version(), "pandoc");
  return l;
}

}  // namespace

json build_manifest(std::span<const analysis::Summary> summaries, const std::string& scene_label,
                    const json& extra) {
  json m;
  m["version"] = summaries.empty() ? std::string(::roughgas::version()) : summaries[0].version;
  m["report_written_by"] = ::roughgas::version();
  m["compiler"] = compiler();
  m["flags"] = flags();
  m["build_type"] = build_type();
  m["libraries"] = libraries();
  m["hardware_threads"] = std::thread::hardware_concurrency();
  m["scene"] = scene_label;
  std::set<std::uint64_t> seeds;
  std::set<int> resamples;
  json replicas = json::array();
  double wall = 0, cpu = 0, simulate = 0, analyse = 0, report = 0;
  std::uint64_t collisions = 0;
  json methods = json::object();
  for (const auto& s : summaries) {
    seeds.insert(s.seed);
    replicas.push_back(s.replicas);
    wall += s.cost.wall_s;
    cpu += s.cost.cpu_s;
    simulate += s.cost.simulate_s;
    analyse += s.cost.analyse_s;
    report += s.cost.report_s;
    collisions += s.cost.collisions;
    for (const auto& [k, o] : s.observables) {
      if (o.bootstrap) resamples.insert(o.bootstrap->resamples);
      if (!methods.contains(k)) methods[k] = o.method;
    }
  }
  m["seeds"] = seeds;
  m["seeding"] =
      "replica k of base seed s draws from its own counter-based (Philox) stream "
      "(s, k): results do not depend on threads or scheduling";
  m["replicas"] = replicas;
  m["bootstrap_resamples"] = resamples;
  m["methods"] = methods;
  m["runs"] = summaries.size();
  m["wall_s"] = wall;
  m["simulate_s"] = simulate;
  m["analyse_s"] = analyse;
  m["report_s"] = report;
  m["cpu_s"] = cpu;
  m["collisions"] = collisions;
  if (extra.is_object())
    for (const auto& [k, v] : extra.items()) m[k] = v;
  return m;
}

namespace {

// Seconds and other measured numbers to 4 significant digits for reading (manifest.json keeps
// them whole); integers and everything else as JSON.
std::string number_text(const json& v) {
  return v.is_number_float() ? fmt(v.get<double>(), 4) : v.dump();
}

}  // namespace

std::string manifest_markdown(const json& m, const std::string& methods_anchor) {
  std::ostringstream o;
  const auto list = [](const json& j) {
    std::string s;
    for (const auto& x : j)
      s += (s.empty() ? "" : ", ") + (x.is_string() ? x.get<std::string>() : x.dump());
    return s.empty() ? std::string("—") : md_inline(s);
  };
  // Every string here may come from a folder made elsewhere (summary.json's version).
  o << "- version (git describe): " << md_inline(m.value("version", "")) << "\n"
    << "- compiler: " << md_inline(m.value("compiler", ""))
    << "; flags: " << md_inline(m.value("flags", ""))
    << "; build: " << md_inline(m.value("build_type", "")) << "\n- libraries: ";
  bool first = true;
  for (const auto& [k, v] : m["libraries"].items()) {
    o << (first ? "" : ", ") << md_inline(k) << " " << md_inline(v.get<std::string>());
    first = false;
  }
  o << "\n- scene: " << md_text(m.value("scene", "")) << "\n"
    << "- seeds: " << list(m["seeds"]) << " (" << md_inline(m.value("seeding", "")) << ")\n"
    << "- replicas per run: " << list(m["replicas"]) << "; runs: " << m["runs"].dump() << "\n"
    << "- bootstrap resamples: " << list(m["bootstrap_resamples"]) << "\n"
    << "- wall time: " << number_text(m["wall_s"]) << " s";
  if (m.value("simulate_s", 0.0) > 0) {
    // This text is written while the report is being made: its time is known only after
    // (manifest.json's report_s and summary.json's cost.report_s then have it).
    o << " (simulation " << fmt(m["simulate_s"].get<double>(), 3) << " s, analysis "
      << fmt(m.value("analyse_s", 0.0), 3) << " s";
    if (m.value("report_s", 0.0) > 0)
      o << ", report " << fmt(m["report_s"].get<double>(), 3) << " s";
    else
      o << "; the report's own time: report_s in manifest.json";
    o << ")";
  }
  o << "; CPU time: " << number_text(m["cpu_s"])
    << " s (simulation, summed over replicas); collisions: " << m["collisions"].dump() << "\n";
  for (const auto& [k, v] : m.items()) {
    static const std::set<std::string> shown = {"version",
                                                "compiler",
                                                "flags",
                                                "build_type",
                                                "libraries",
                                                "scene",
                                                "seeds",
                                                "seeding",
                                                "replicas",
                                                "runs",
                                                "bootstrap_resamples",
                                                "wall_s",
                                                "simulate_s",
                                                "analyse_s",
                                                "report_s",
                                                "cpu_s",
                                                "collisions",
                                                "methods",
                                                "report_written_by",
                                                "hardware_threads",
                                                "files"};  // the folder's list, for --replace
    if (shown.count(k)) continue;
    o << "- " << md_inline(k) << ": "
      << md_text(v.is_string() ? v.get<std::string>() : number_text(v)) << "\n";
  }
  if (!methods_anchor.empty()) {
    o << "- methods: see [Methods](#" << methods_anchor << ")\n";
    return o.str();
  }
  o << "- methods:\n";
  for (const auto& [k, v] : m["methods"].items())
    o << "  - " << md_inline(k) << ": " << md_text(v.get<std::string>()) << "\n";
  return o.str();
}

void update_manifest_cost(const std::string& dir, const analysis::Summary& summary,
                          const std::vector<std::string>& files) {
  const std::string path = dir + "/manifest.json";
  json m = read_json(path);
  const auto& c = summary.cost;
  m["wall_s"] = c.wall_s;
  m["simulate_s"] = c.simulate_s;
  m["analyse_s"] = c.analyse_s;
  m["report_s"] = c.report_s;
  if (!files.empty()) m["files"] = files;
  write_text_atomic(path, m.dump(2) + "\n");
}

std::optional<std::vector<std::string>> manifest_files(const std::string& dir) {
  try {
    const json m = read_json(dir + "/manifest.json");
    if (!m.is_object() || !m.contains("files") || !m["files"].is_array()) return std::nullopt;
    std::vector<std::string> out;
    for (const auto& f : m["files"]) {
      if (!f.is_string()) return std::nullopt;  // not what roughgas writes: not trusted
      const std::string name = f.get<std::string>();
      if (name.empty() || name == "." || name == ".." || name.find('/') != std::string::npos ||
          name.find('\0') != std::string::npos)
        return std::nullopt;
      out.push_back(name);
    }
    return out;
  } catch (const std::exception&) {
    return std::nullopt;  // missing, unreadable or malformed: no list
  }
}

}  // namespace roughgas::reports
