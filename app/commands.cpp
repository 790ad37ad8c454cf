#include "app/commands.hpp"

#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <sstream>
#include <thread>

#include "analysis/summarize.hpp"
#include "scene/input_error.hpp"
#include "scene/parser.hpp"
#include "serial/bytes.hpp"
#include "ensemble/ensemble.hpp"
#ifdef ROUGHGAS_MPI
#include "ensemble/mpi/mpi_ensemble.hpp"
#endif
#include "theory/mean_field.hpp"
#include "reports/report.hpp"
#include "reports/run_outputs.hpp"

namespace roughgas::app {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

std::atomic<bool> g_interrupt{false};
extern "C" void on_signal(int) {
  g_interrupt.store(true);
}

// Under mpirun every rank computes; only rank 0 writes files and prints.
bool writer_rank() {
#ifdef ROUGHGAS_MPI
  return mpi::world_rank() == 0;
#else
  return true;
#endif
}
bool distributed() {
#ifdef ROUGHGAS_MPI
  return mpi::world_size() > 1;
#else
  return false;
#endif
}

// Without [initial], start where the replica should end up, so little of the run is transient:
// the mean-field steady state when driven, the homogeneous cooling ratio when cooling.
void resolve_initial_state(Scene& scene) {
  if (scene.initial_given) return;
  auto& m = scene.model;
  const double H = m.rotational ? m.rotational->f_dr * m.rotational->T_dr : 0.0;
  const auto p = theory::predict(m.area_fraction, m.q, m.r, m.r_t, H);
  m.T_tr0 = 1.0;
  m.T_rot0 = 1.0;
  if (m.rotational && !m.translational && p.steady.exists) {
    m.T_tr0 = p.steady.T_tr;
    m.T_rot0 = p.steady.T_rot;
  } else if (!m.rotational && !m.translational && p.cooling.exists && p.cooling.R) {
    m.T_rot0 = *p.cooling.R;
  }
}

json initial_json(const Scene& scene) {
  return {{"T_tr", scene.model.T_tr0},
          {"T_rot", scene.model.T_rot0},
          {"from", scene.initial_given ? "scene [initial]"
                                       : "mean-field steady state (homogeneous cooling ratio when "
                                         "undriven; 1 where neither exists)"}};
}

}  // namespace

Scene load_scene(const CommandLine& cl, std::vector<std::string> extra) {
  std::vector<std::string> overrides = cl.sets;
  if (cl.replicas) overrides.push_back("run.replicas=" + std::to_string(*cl.replicas));
  if (cl.seed) overrides.push_back("run.seed=" + std::to_string(*cl.seed));
  overrides.insert(overrides.end(), extra.begin(), extra.end());
  Scene scene = parse_scene_file(cl.scene, overrides);
  resolve_initial_state(scene);
  return scene;
}

int thread_count(const CommandLine& cl) {
  if (cl.threads) return *cl.threads;
#ifdef ROUGHGAS_MPI
  if (distributed()) return mpi::default_threads();  // the node's cores shared by its ranks
#endif
  return std::max(1u, std::thread::hardware_concurrency());
}

// Creates DIR and proves it is writable before anything runs (bad input: exit 2).
void prepare_output_dir(const std::string& dir) {
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) throw InputError("cannot create output directory " + dir + ": " + ec.message());
  const std::string probe = dir + "/.roughgas-write-test";
  {
    std::ofstream f(probe);
    if (!f) throw InputError("output directory " + dir + " is not writable");
  }
  fs::remove(probe, ec);
}

class ProgressPrinter {
 public:
  ProgressPrinter(bool quiet, std::uint64_t expected_collisions)
      : quiet_(quiet), tty_(isatty(2)), expected_(expected_collisions) {}
  void operator()(const Progress& p) {
    if (quiet_) return;
    // On a terminal redraw one line; in a log, print a plain line every 10 s.
    if (!tty_ && p.elapsed_s - last_ < 10.0 && p.done < p.total) return;
    last_ = p.elapsed_s;
    const double rate = p.elapsed_s > 0 ? p.collisions / p.elapsed_s : 0.0;
    const double left = expected_ > p.collisions ? double(expected_ - p.collisions) : 0.0;
    char buf[200];
    std::snprintf(buf, sizeof buf, "replicas %d/%d done, %.2f M collisions/s, ETA %.0f s", p.done,
                  p.total, rate / 1e6, rate > 0 ? left / rate : 0.0);
    if (tty_) {
      std::fprintf(stderr, "\r%s\033[K", buf);
      if (p.done == p.total) std::fprintf(stderr, "\n");
    } else {
      std::fprintf(stderr, "%s\n", buf);
    }
  }

 private:
  bool quiet_, tty_;
  std::uint64_t expected_;
  double last_ = -1e9;
};

std::string fingerprint(const Scene& scene) {
  return scene_to_toml(scene);
}

namespace {

// Summary and every result file of finished replicas [first, last) of scene, into dir.
EnsembleOutcome write_scene_outputs(const Scene& scene, const std::string& dir, int first, int last,
                                    const CommandLine& cl, const SceneRunOptions& opts,
                                    EnsembleRun run) {
  EnsembleOutcome out;
  if (run.interrupted) {
    out.interrupted = true;
    return out;
  }
  Cost cost;
  cost.wall_s = run.wall_s;
  for (const auto& r : run.results) cost.cpu_s += r.cpu_s, cost.collisions += r.collisions_total;
  AnalysisOptions ao = opts.analysis ? *opts.analysis : AnalysisOptions{};
  ao.threads = thread_count(cl);
  ao.bootstrap_resamples = scene.observe.bootstrap;
  json resolved = scene_to_json(scene);
  out.summary = summarize(scene, resolved, run.results, first, last, cost, ao);
  out.summary["initial"] = initial_json(scene);
  if (opts.analysis)
    out.summary["analysis"] = {{"bootstrap_resamples", ao.bootstrap_resamples}, {"toys", ao.toys}};
  write_text_atomic(dir + "/scene.toml", scene_to_toml(scene));
  save_results(dir + "/replicas.bin", scene_to_toml(scene), first, last, run.results);
  reports::write_run_outputs(dir, scene, out.summary, run.results);
  reports::write_report(dir);
  std::error_code ec;
  fs::remove(dir + "/checkpoint.bin", ec);
  out.results = std::move(run.results);
  return out;
}

}  // namespace

#ifdef ROUGHGAS_MPI
namespace {
// The `roughgas run` command that recreates the scene exactly (same fingerprint, name and
// source; overrides in load_scene's order), for the note listing what a stopped MPI run misses.
std::string rerun_command(const CommandLine& cl, const std::vector<std::string>& extra) {
  const auto quote = [](const std::string& s) {
    if (!s.empty() && s.find_first_not_of("abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ"
                                          "0123456789_./=:,+-") == std::string::npos)
      return s;
    std::string q = "'";
    for (char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
    return q + "'";
  };
  std::string c = "roughgas run " + quote(cl.scene);
  for (const auto& s : cl.sets) c += " --set " + quote(s);
  if (cl.replicas) c += " --set run.replicas=" + std::to_string(*cl.replicas);
  if (cl.seed) c += " --set run.seed=" + std::to_string(*cl.seed);
  for (const auto& s : extra) c += " --set " + quote(s);
  return c;
}
}  // namespace
#endif

// Runs replicas [first, last) of scene into dir and writes every result file there.
EnsembleOutcome run_scene_into(const Scene& scene, const std::string& dir, int first, int last,
                               const CommandLine& cl, const SceneRunOptions& opts) {
  const std::string& resume_from = opts.resume_from;
  EnsembleOptions o;
  o.first = first;
  o.last = last;
  o.threads = thread_count(cl);
  if (opts.checkpoint) {
    o.checkpoint_every_s = cl.checkpoint_every;
    o.checkpoint_path = dir + "/checkpoint.bin";
  }
  o.fingerprint = scene_to_toml(scene);
  o.interrupt = &g_interrupt;
  o.progress_interval_s = isatty(2) ? 0.5 : 1.0;
  if (opts.progress) {
    const auto per_replica = static_cast<std::uint64_t>((scene.run.equilibrate + scene.run.sample) *
                                                        scene.model.N / 2.0);
    o.on_progress = ProgressPrinter(cl.quiet, per_replica * (last - first));
  }

  EnsembleRun run;
#ifdef ROUGHGAS_MPI
  if (distributed()) {
    auto d =
        mpi::run_distributed({{&scene, first, last, o.fingerprint, dir, rerun_command(cl, {})}}, o);
    if (!d.writer) return {};
    if (!d.complete) throw std::runtime_error(d.failure);
    return write_scene_outputs(scene, dir, first, last, cl, opts, std::move(d.runs[0]));
  }
#endif
  try {
    run = run_ensemble(scene, o, resume_from);
  } catch (const std::runtime_error& e) {
    if (!resume_from.empty())
      throw InputError("cannot resume from " + resume_from + ": " + e.what());
    throw;
  }
  return write_scene_outputs(scene, dir, first, last, cl, opts, std::move(run));
}

void print_summary_line(const json& s, const std::string& dir) {
  const auto& obs = s["observables"];
  std::ostringstream o;
  for (const char* k : {"T_tr", "T_rot", "R", "collision_rate", "alpha_omega", "alpha_v"})
    if (obs.contains(k)) o << "  " << k << " = " << obs[k]["text"].get<std::string>() << "\n";
  std::cout << o.str() << "  steady state: "
            << (s["steady_state"]["reached"].get<bool>() ? "reached" : "NOT reached") << " ("
            << s["steady_state"]["detail"].get<std::string>() << ")\n"
            << "results in " << dir << "/ (summary.json, report.md, report.html)\n";
}

void install_signal_handlers() {
  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);
}

int run_command(const CommandLine& cl) {
  const Scene scene = load_scene(cl);
  int first = 0, last = scene.run.replicas;
  if (cl.replica_range) {
    std::tie(first, last) = *cl.replica_range;
    if (last > scene.run.replicas)
      throw InputError("--replicas " + std::to_string(first) + ":" + std::to_string(last) +
                       " must lie within 0:" + std::to_string(scene.run.replicas) +
                       " (run.replicas of the scene)");
  }
  std::string dir = cl.out;
  if (dir.empty()) dir = !cl.resume.empty() ? cl.resume : "runs/" + scene.name;
  std::string resume_from;
  if (!cl.resume.empty()) {
    resume_from = cl.resume + "/checkpoint.bin";
    if (!fs::exists(resume_from))
      throw InputError("--resume " + cl.resume + ": no checkpoint.bin there");
    if (distributed())
      throw InputError(
          "--resume continues a single-process run: run it without mpirun (an "
          "MPI run saves finished replicas as shards in DIR/partial instead)");
  }
  const bool created = !fs::exists(dir);
  if (writer_rank()) prepare_output_dir(dir);
  EnsembleOutcome out;
  try {
    SceneRunOptions opts;
    opts.resume_from = resume_from;
    out = run_scene_into(scene, dir, first, last, cl, opts);
  } catch (const InputError&) {
    // Bad input leaves nothing behind, not even the folder this call made.
    std::error_code ec;
    if (created && writer_rank() && fs::is_empty(dir, ec)) fs::remove(dir, ec);
    throw;
  }
  if (!writer_rank()) return kExitOk;
  if (out.interrupted) {
    std::fprintf(stderr,
                 "roughgas: interrupted; checkpoint written to %s/checkpoint.bin; continue with: "
                 "roughgas run %s --resume %s\n",
                 dir.c_str(), cl.scene.c_str(), dir.c_str());
    return kExitInterrupted;
  }
  if (!cl.quiet) print_summary_line(out.summary, dir);
  return out.summary["replica_failures"].empty() ? kExitOk : kExitFailure;
}

int theory_command(const CommandLine& cl) {
  const Scene scene = load_scene(cl);
  std::cout << theory_json(scene).dump(2) << "\n";
  return kExitOk;
}

int merge_command(const CommandLine& cl) {
  if (cl.shards.empty()) throw InputError("merge needs at least one shard directory");
  std::vector<SavedResults> shards;
  std::string scene_toml;
  json cost_sum = {{"wall_s", 0.0}, {"cpu_s", 0.0}};
  json resolved, initial;  // as the shards recorded them (name and source included)
  for (const auto& d : cl.shards) {
    try {
      shards.push_back(load_results(d + "/replicas.bin"));
    } catch (const std::exception& e) {
      throw InputError("shard " + d + ": " + e.what());
    }
    if (scene_toml.empty()) scene_toml = shards.back().fingerprint;
    if (shards.back().fingerprint != scene_toml)
      throw InputError("shard " + d + " was run with another scene or seed than " + cl.shards[0]);
    std::ifstream sf(d + "/summary.json");
    try {
      const auto s = json::parse(sf);
      if (resolved.is_null()) resolved = s.at("scene"), initial = s.value("initial", json());
      cost_sum["wall_s"] = cost_sum["wall_s"].get<double>() + s["cost"]["wall_s"].get<double>();
      cost_sum["cpu_s"] = cost_sum["cpu_s"].get<double>() + s["cost"]["cpu_s"].get<double>();
    } catch (const std::exception&) {
      // cost is informational only
    }
  }
  Scene scene = parse_scene_string(scene_toml, {}, "merged");
  std::sort(shards.begin(), shards.end(),
            [](const auto& a, const auto& b) { return a.first < b.first; });
  std::vector<ReplicaResult> all;
  int expect = 0;
  for (auto& s : shards) {
    if (s.first != expect)
      throw InputError("shards do not cover replicas " + std::to_string(expect) + ":" +
                       std::to_string(s.first) + " (overlap or gap)");
    for (auto& r : s.results) all.push_back(std::move(r));
    expect = s.last;
  }
  if (expect != scene.run.replicas)
    throw InputError("shards cover replicas 0:" + std::to_string(expect) + " of " +
                     std::to_string(scene.run.replicas) +
                     "; run the missing ones with --replicas " + std::to_string(expect) + ":" +
                     std::to_string(scene.run.replicas));
  const std::string dir = cl.out;
  prepare_output_dir(dir);
  Cost cost;
  cost.wall_s = cost_sum["wall_s"].get<double>();
  cost.cpu_s = cost_sum["cpu_s"].get<double>();
  for (const auto& r : all) cost.collisions += r.collisions_total;
  AnalysisOptions ao;
  ao.threads = thread_count(cl);
  ao.bootstrap_resamples = scene.observe.bootstrap;
  resolve_initial_state(scene);
  if (resolved.is_null()) {
    resolved = scene_to_json(scene);
    initial = initial_json(scene);
  }
  scene.name = resolved.value("name", scene.name);
  scene.source_path = resolved.value("source", scene.source_path);
  auto summary = summarize(scene, resolved, all, 0, scene.run.replicas, cost, ao);
  summary["initial"] = initial;
  write_text_atomic(dir + "/scene.toml", scene_toml);
  save_results(dir + "/replicas.bin", scene_toml, 0, scene.run.replicas, all);
  reports::write_run_outputs(dir, scene, summary, all);
  reports::write_report(dir);
  if (!cl.quiet) print_summary_line(summary, dir);
  return kExitOk;
}

int report_command(const CommandLine& cl) {
  const std::string dir = cl.dir;
  if (!fs::exists(dir + "/summary.json") && !fs::exists(dir + "/sweep.json") &&
      !fs::exists(dir + "/paper.json") && !fs::exists(dir + "/cost.json"))
    throw InputError("report " + dir +
                     ": no summary.json, sweep.json, cost.json or paper.json there");
  reports::write_report(dir);
  std::cout << "report rebuilt in " << dir << "/report.md\n";
  return kExitOk;
}

int sweep_command(const CommandLine& cl) {
  if (cl.vary.empty()) throw InputError("sweep needs --vary KEY=V1,V2,...");
  // A key may be a comma-separated tuple varied together ("a,b=1:2,3:4" zips a and b), e.g.
  // f_dr and T_dr at fixed H_dr = f_dr T_dr for the driving-frequency check.
  struct Axis {
    std::vector<std::string> keys;
    std::vector<std::vector<std::string>> values;
  };
  std::vector<Axis> axes;
  for (const auto& [key, vals] : cl.vary) {
    Axis a;
    std::stringstream ks(key);
    for (std::string k; std::getline(ks, k, ',');) a.keys.push_back(k);
    for (const auto& v : vals) {
      std::vector<std::string> tuple;
      std::stringstream vs(v);
      for (std::string x; std::getline(vs, x, ':');) tuple.push_back(x);
      if (tuple.size() != a.keys.size())
        throw InputError("--vary " + key + ": value '" + v + "' needs " +
                         std::to_string(a.keys.size()) + " ':'-separated parts");
      a.values.push_back(tuple);
    }
    if (a.values.empty()) throw InputError("--vary " + key + " has no values");
    axes.push_back(std::move(a));
  }
  // Cartesian product, first axis slowest; validate every point before running any.
  std::vector<std::vector<std::string>> points{{}};
  for (const auto& a : axes) {
    std::vector<std::vector<std::string>> next;
    for (const auto& p : points)
      for (const auto& tuple : a.values) {
        auto q = p;
        for (std::size_t i = 0; i < a.keys.size(); ++i) q.push_back(a.keys[i] + "=" + tuple[i]);
        next.push_back(std::move(q));
      }
    points = std::move(next);
  }
  std::vector<Scene> scenes;
  for (const auto& p : points) scenes.push_back(load_scene(cl, p));
  const std::string dir = cl.out.empty() ? "runs/sweep-" + scenes[0].name : cl.out;
  if (writer_rank()) prepare_output_dir(dir);
  std::vector<EnsembleRun> distributed_runs;
#ifdef ROUGHGAS_MPI
  // Under mpirun all points x replicas form one pool, so no rank idles between points.
  if (distributed()) {
    EnsembleOptions o;
    o.threads = thread_count(cl);
    o.checkpoint_every_s = cl.checkpoint_every;
    o.interrupt = &g_interrupt;
    o.progress_interval_s = isatty(2) ? 0.5 : 1.0;
    std::uint64_t expected = 0;
    std::vector<mpi::Job> jobs;
    for (std::size_t k = 0; k < scenes.size(); ++k) {
      const auto& sc = scenes[k];
      expected += static_cast<std::uint64_t>((sc.run.equilibrate + sc.run.sample) * sc.model.N /
                                             2.0 * sc.run.replicas);
      const std::string pdir = dir + "/point-" + std::to_string(k);
      if (writer_rank()) prepare_output_dir(pdir);
      jobs.push_back(
          {&sc, 0, sc.run.replicas, scene_to_toml(sc), pdir, rerun_command(cl, points[k])});
    }
    o.on_progress = ProgressPrinter(cl.quiet, expected);
    auto d = mpi::run_distributed(jobs, o);
    if (!d.writer) return kExitOk;
    if (!d.complete) throw std::runtime_error(d.failure);
    distributed_runs = std::move(d.runs);
  }
#endif

  json sweep = {{"version", ROUGHGAS_VERSION}, {"scene", cl.scene}, {"points", json::array()}};
  json vary = json::array();
  for (const auto& a : axes) vary.push_back(a.keys);
  sweep["vary"] = vary;
  for (std::size_t k = 0; k < points.size(); ++k) {
    const std::string pdir = dir + "/point-" + std::to_string(k);
    prepare_output_dir(pdir);
    if (!cl.quiet) {
      std::string label;
      for (const auto& s : points[k]) label += (label.empty() ? "" : " ") + s;
      std::fprintf(stderr, "point %zu/%zu: %s\n", k + 1, points.size(), label.c_str());
    }
    auto out = distributed_runs.empty()
                   ? run_scene_into(scenes[k], pdir, 0, scenes[k].run.replicas, cl)
                   : write_scene_outputs(scenes[k], pdir, 0, scenes[k].run.replicas, cl, {},
                                         std::move(distributed_runs[k]));
    if (out.interrupted) {
      std::fprintf(stderr, "roughgas: interrupted during point %zu; finished points are in %s\n", k,
                   dir.c_str());
      return kExitInterrupted;
    }
    json point = out.summary;
    json set = json::object();
    for (const auto& s : points[k]) {
      const auto eq = s.find('=');
      set[s.substr(0, eq)] = s.substr(eq + 1);
    }
    point["point"] = set;
    point["directory"] = "point-" + std::to_string(k);
    sweep["points"].push_back(point);
  }
  reports::write_sweep_outputs(dir, sweep);
  if (!cl.quiet)
    std::cout << "sweep results in " << dir << "/ (sweep.json, sweep.csv, report.md)\n";
  return kExitOk;
}

}  // namespace roughgas::app
