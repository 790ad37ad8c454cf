#include "app/runner.hpp"

#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <sstream>
#include <thread>

#include "analysis/estimates.hpp"
#include "ensemble/ensemble.hpp"
#include "ensemble/memory.hpp"
#include "format/value_error.hpp"
#include "scene/input_error.hpp"
#include "scene/parser.hpp"
#include "serial/bytes.hpp"
#ifdef ROUGHGAS_MPI
#include "ensemble/mpi/mpi_ensemble.hpp"
#endif
#include "reports/report.hpp"
#include "reports/run_outputs.hpp"

namespace roughgas::app {

namespace fs = std::filesystem;

namespace {

std::atomic<bool> g_interrupt{false};
extern "C" void on_signal(int) {
  g_interrupt.store(true);
}

#ifdef ROUGHGAS_MPI
bool distributed() {
  return mpi::world_size() > 1;
}
#endif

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

std::uint64_t expected_collisions(const Scene& scene, int replicas) {
  return static_cast<std::uint64_t>((scene.run.equilibrate + scene.run.sample) * scene.model.N /
                                    2.0) *
         replicas;
}

EnsembleOptions ensemble_options(const CommandLine& cl) {
  EnsembleOptions o;
  o.threads = thread_count(cl);
  o.interrupt = &g_interrupt;
  o.progress_interval_s = isatty(2) ? 0.5 : 1.0;
  return o;
}

analysis::Cost cost_of(const EnsembleRun& run) {
  analysis::Cost cost;
  cost.wall_s = run.wall_s;
  for (const auto& r : run.results) cost.cpu_s += r.cpu_s, cost.collisions += r.collisions_total;
  return cost;
}

#ifdef ROUGHGAS_MPI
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
#endif

// The points of a sweep plan: each a list of KEY=VALUE overrides (grid, first axis slowest).
std::vector<std::vector<std::string>> sweep_points(const SweepPlan& plan) {
  std::vector<std::vector<std::string>> points{{}};
  for (const auto& a : plan.axes) {
    std::vector<std::vector<std::string>> next;
    for (const auto& p : points)
      for (const auto& tuple : a.values) {
        auto q = p;
        for (std::size_t i = 0; i < a.keys.size(); ++i) q.push_back(a.keys[i] + "=" + tuple[i]);
        next.push_back(std::move(q));
      }
    points = std::move(next);
  }
  return points;
}

}  // namespace

void resolve_initial_state(Scene& scene) {
  if (scene.initial_given) return;
  auto& m = scene.model;
  m.T_tr0 = 1.0;
  m.T_rot0 = 1.0;
  const auto p = analysis::theory_for(scene).prediction;
  if ((m.rotational || m.translational) && p.steady.exists) {
    m.T_tr0 = p.steady.T_tr;
    if (p.steady.T_rot > 0) m.T_rot0 = p.steady.T_rot;  // 0: rotation decoupled (r_t = -1)
  } else if (!m.rotational && !m.translational && p.cooling.exists && p.cooling.R) {
    m.T_rot0 = *p.cooling.R;
  }
}

bool writer_rank() {
#ifdef ROUGHGAS_MPI
  return mpi::world_rank() == 0;
#else
  return true;
#endif
}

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

void prepare_output_dir(const std::string& dir) {
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) throw InputError("cannot create output directory " + dir + ": " + ec.message());
  try {
    discard_temp_file(make_temp_file(dir + "/.roughgas-write-test"));
  } catch (const std::exception&) {
    throw InputError("output directory " + dir + " is not writable");
  }
}

std::string resume_command(const CommandLine& cl, const std::string& dir) {
  std::vector<std::string> w = {cl.argv.empty() ? std::string("roughgas") : cl.argv[0], "run",
                                cl.scene};
  for (const auto& s : cl.sets) w.insert(w.end(), {"--set", s});
  if (cl.replica_range)
    w.insert(w.end(), {"--replicas", std::to_string(cl.replica_range->first) + ":" +
                                         std::to_string(cl.replica_range->second)});
  if (cl.replicas) w.insert(w.end(), {"--replicas", std::to_string(*cl.replicas)});
  if (cl.seed) w.insert(w.end(), {"--seed", std::to_string(*cl.seed)});
  if (cl.threads) w.insert(w.end(), {"--threads", std::to_string(*cl.threads)});
  if (cl.checkpoint_every > 0) {
    char buf[40];
    std::snprintf(buf, sizeof buf, "%.17g", cl.checkpoint_every);
    w.insert(w.end(), {"--checkpoint-every", buf});
  }
  if (cl.quiet) w.push_back("--quiet");
  w.insert(w.end(), {"--resume", dir});
  return shell_words(w);
}

analysis::Summary write_outputs(const Scene& scene, const std::string& dir,
                                std::span<const ReplicaResult> results, const analysis::Cost& cost,
                                const CommandLine& cl, const RunOptions& opts) {
  // The replica results first: once replicas.bin and scene.toml are there, `roughgas report
  // DIR` rebuilds everything else, so a full disk or a signal during the analysis loses no
  // simulation.
  const std::string fingerprint = scene_fingerprint(scene);
  const int first = results.empty() ? 0 : results.front().index;
  std::error_code ec;
  const bool checkpoint = fs::exists(dir + "/checkpoint.bin", ec);
  try {
    write_text_atomic(dir + "/scene.toml", scene_to_toml(scene));
    save_results(dir + "/replicas.bin", fingerprint, first, first + int(results.size()),
                 std::vector<ReplicaResult>(results.begin(), results.end()));
  } catch (const std::exception& e) {
    throw std::runtime_error(std::string(e.what()) + "; kept: " +
                             (checkpoint ? dir + "/checkpoint.bin (resume from it)"
                                         : std::string("nothing of this run")));
  }
  analysis::AnalysisOptions ao = opts.analysis ? *opts.analysis : analysis::AnalysisOptions{};
  ao.threads = thread_count(cl);
  ao.bootstrap_resamples = scene.observe.bootstrap;
  ao.interrupt = &g_interrupt;
  auto summary = analysis::summarize(scene, results, ao);
  if (g_interrupt.load())
    throw Interrupted("interrupted during the analysis; kept: " + dir + "/replicas.bin and " + dir +
                      "/scene.toml (`roughgas report " + dir + "` finishes the folder)");
  summary.cost = cost;
  if (opts.analysis) summary.analysis = analysis::AnalysisRecord{ao.bootstrap_resamples, ao.toys};
  fs::remove(dir + "/checkpoint.bin", ec);
  write_run_files(dir, summary, results);
  return summary;
}

void write_run_files(const std::string& dir, const analysis::Summary& summary,
                     std::span<const ReplicaResult> results) {
  try {
    reports::write_run_outputs(dir, summary, results);
    reports::write_run_report(dir, summary);
    // The completion marker, after every other file of the folder (docs/contracts.md).
    reports::write_summary_json(dir, summary);
  } catch (const std::exception& e) {
    throw std::runtime_error(std::string(e.what()) + "; kept: " + dir + "/replicas.bin and " + dir +
                             "/scene.toml (`roughgas report " + dir +
                             "` finishes the folder once there is space)");
  }
}

RunOutcome run_into(const Scene& scene, const std::string& dir, int first, int last,
                    const CommandLine& cl, const RunOptions& opts) {
  EnsembleOptions o = ensemble_options(cl);
  o.first = first;
  o.last = last;
  if (opts.checkpoint) {
    o.checkpoint_every_s = cl.checkpoint_every;
    o.checkpoint_path = dir + "/checkpoint.bin";
  }
  o.fingerprint = scene_fingerprint(scene);
  if (opts.progress)
    o.on_progress = ProgressPrinter(cl.quiet, expected_collisions(scene, last - first));

  EnsembleRun run;
#ifdef ROUGHGAS_MPI
  if (distributed()) {
    auto d =
        mpi::run_distributed({{&scene, first, last, o.fingerprint, dir, rerun_command(cl, {})}}, o);
    if (!d.writer) return {};
    if (!d.complete) throw std::runtime_error(d.failure);
    run = std::move(d.runs[0]);
  } else
#endif
  {
    try {
      run = run_ensemble(scene, o, opts.resume_from);
    } catch (const InputError&) {
      throw;
    } catch (const std::runtime_error& e) {
      // Stopped by a signal, and the checkpoint could not be written (full disk): still an
      // interruption, said as such.
      if (g_interrupt.load() && !o.checkpoint_path.empty()) {
        RunOutcome out;
        out.interrupted = true;
        out.checkpoint_error = e.what();
        return out;
      }
      if (!opts.resume_from.empty())
        throw InputError("cannot resume from " + opts.resume_from + ": " + e.what());
      throw;
    }
  }
  RunOutcome out;
  if (run.interrupted) {
    out.interrupted = true;
    return out;
  }
  out.summary = write_outputs(scene, dir, run.results, cost_of(run), cl, opts);
  return out;
}

std::optional<analysis::Sweep> run_sweep_into(const CommandLine& cl, const SweepPlan& plan,
                                              const std::string& dir, const RunOptions& opts) {
  // Validate every point before running any (bad input: nothing written).
  const auto points = sweep_points(plan);
  std::vector<Scene> scenes;
  for (const auto& p : points) {
    std::vector<std::string> ov = plan.base;
    ov.insert(ov.end(), p.begin(), p.end());
    // --set applies first in load_scene; applied again after the point, it wins.
    if (plan.command_line_wins) ov.insert(ov.end(), cl.sets.begin(), cl.sets.end());
    scenes.push_back(load_scene(cl, ov));
  }
  // Every point must fit in memory before any runs (bad input otherwise: nothing written).
  for (const auto& sc : scenes)
    check_memory(sc, std::min(thread_count(cl), sc.run.replicas), sc.run.replicas);
  OutputFolder folder;
  if (writer_rank()) {
    if (plan.claim) {
      folder = claim_output_folder(dir, cl, *plan.claim);
    } else {
      prepare_output_dir(dir);
    }
  }
  std::vector<EnsembleRun> distributed_runs;
#ifdef ROUGHGAS_MPI
  // Under mpirun all points x replicas form one pool, so no rank idles between points.
  if (distributed()) {
    EnsembleOptions o = ensemble_options(cl);
    o.checkpoint_every_s = cl.checkpoint_every;
    std::uint64_t expected = 0;
    std::vector<mpi::Job> jobs;
    for (std::size_t k = 0; k < scenes.size(); ++k) {
      const auto& sc = scenes[k];
      expected += expected_collisions(sc, sc.run.replicas);
      const std::string pdir = dir + "/point-" + std::to_string(k);
      if (writer_rank()) prepare_output_dir(pdir);
      jobs.push_back(
          {&sc, 0, sc.run.replicas, scene_fingerprint(sc), pdir, rerun_command(cl, points[k])});
    }
    o.on_progress = ProgressPrinter(cl.quiet, expected);
    auto d = mpi::run_distributed(jobs, o);
    if (!d.writer) return analysis::Sweep{};
    if (!d.complete) throw std::runtime_error(d.failure);
    distributed_runs = std::move(d.runs);
  }
#endif
  analysis::Sweep sweep;
  sweep.version = ROUGHGAS_VERSION;
  sweep.scene_path = cl.scene;
  for (const auto& a : plan.axes) sweep.vary.push_back(a.keys);
  for (std::size_t k = 0; k < points.size(); ++k) {
    const std::string name = "point-" + std::to_string(k);
    const std::string pdir = dir + "/" + name;
    prepare_output_dir(pdir);
    if (!cl.quiet) {
      std::string label;
      for (const auto& s : points[k]) label += (label.empty() ? "" : " ") + s;
      std::fprintf(stderr, "%spoint %zu/%zu: %s\n", plan.label.c_str(), k + 1, points.size(),
                   label.c_str());
    }
    analysis::SweepPoint point;
    if (distributed_runs.empty()) {
      auto out = run_into(scenes[k], pdir, 0, scenes[k].run.replicas, cl, opts);
      if (out.interrupted) {
        std::fprintf(stderr, "roughgas: interrupted during point %zu; finished points are in %s\n",
                     k, dir.c_str());
        return std::nullopt;
      }
      point.summary = std::move(out.summary);
    } else {
      const auto& run = distributed_runs[k];
      point.summary = write_outputs(scenes[k], pdir, run.results, cost_of(run), cl, opts);
    }
    for (const auto& s : points[k]) {
      const auto eq = s.find('=');
      point.values.emplace_back(s.substr(0, eq), s.substr(eq + 1));
    }
    point.directory = name;
    sweep.points.push_back(std::move(point));
  }
  // sweep.csv and the report, then sweep.json: the sweep's completion marker.
  reports::write_sweep_outputs(dir, sweep);
  return sweep;
}

void print_summary_line(const analysis::Summary& s, const std::string& dir) {
  std::ostringstream o;
  bool systematic = false;
  for (const char* k : {"T_tr", "T_rot", "R", "collision_rate", "alpha_omega", "alpha_v"}) {
    const auto* obs = s.find(k);
    if (!obs) continue;
    o << "  " << k << " = " << obs->text;
    // A fitted exponent shows its fit-range systematic as a second bracket, in the same digits.
    if (obs->error && obs->systematic_fit_range) {
      const auto parts = format::pdg_parts(
          obs->value, *obs->error, analysis::error_digits(s.replicas - s.replica_failures.size()));
      if (parts.ok) {
        o << "(" << std::llround(*obs->systematic_fit_range * std::pow(10.0, -parts.last_place))
          << ")";
        systematic = true;
      }
    }
    o << "\n";
  }
  if (systematic)
    o << "  (alpha: first bracket statistical, bootstrap over replicas; second the fit-range "
         "systematic, the spread of alpha over fit ranges |x| <= 3..6 sigma)\n";
  for (const auto& f : s.replica_failures)
    o << "  replica " << f.replica << " failed: " << f.status << "\n";
  std::cout << o.str() << "  steady state: " << s.steady_state.verdict << " ("
            << s.steady_state.detail << ")\n"
            << "results in " << dir << "/ (summary.json, report.md, report.html)\n";
}

void install_signal_handlers() {
  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);
}

}  // namespace roughgas::app
