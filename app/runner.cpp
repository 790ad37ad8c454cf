#include "app/runner.hpp"

#include <signal.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <sstream>
#include <string_view>
#include <thread>

#include "analysis/estimates.hpp"
#include "analysis/goodness_of_fit.hpp"
#include "analysis/initial_state.hpp"
#include "analysis/target.hpp"
#include "analysis/version.hpp"
#include "app/progress.hpp"
#include "app/run_time.hpp"
#include "ensemble/ensemble.hpp"
#include "ensemble/memory.hpp"
#include "fitting/work_context.hpp"
#include "format/value_error.hpp"
#include "scene/input_error.hpp"
#include "scene/keys.hpp"
#include "scene/parser.hpp"
#include "serial/bytes.hpp"
#ifdef ROUGHGAS_MPI
#include "ensemble/mpi/mpi_ensemble.hpp"
#endif
#include <nlohmann/json.hpp>

#include "reports/process.hpp"
#include "reports/report.hpp"
#include "reports/report_parts.hpp"
#include "reports/run_outputs.hpp"

namespace roughgas::app {

namespace fs = std::filesystem;

namespace {

using Clock = std::chrono::steady_clock;

std::atomic<bool> g_interrupt{false};
extern "C" void on_signal(int) {
  g_interrupt.store(true);
}

#ifdef ROUGHGAS_MPI
bool distributed() {
  return mpi::world_size() > 1;
}
#endif

const std::atomic<bool>& stop_flag(const RunRequest& req) {
  return req.stop ? *req.stop : g_interrupt;
}

EnsembleOptions ensemble_options(const RunRequest& req) {
  EnsembleOptions o;
  o.threads = thread_count(req);
  o.interrupt = &stop_flag(req);
  o.progress_interval_s = isatty(2) ? 0.5 : 1.0;
  // Said even with --quiet: the run goes on, but without the safety net it was asked for.
  o.on_warning = [](const std::string& m) {
    std::fprintf(stderr, "%sroughgas: warning: %s\n", isatty(2) ? "\r\033[K" : "", m.c_str());
  };
  return o;
}

analysis::Cost cost_of(const EnsembleRun& run) {
  analysis::Cost cost;
  cost.wall_s = run.wall_s;  // write_outputs adds the analysis and the report
  cost.simulate_s = run.wall_s;
  for (const auto& r : run.results) cost.cpu_s += r.cpu_s, cost.collisions += r.collisions_total;
  for (const auto& r : run.results) cost.prepare_s += r.prepare_s;
  return cost;
}

// A shard (--replicas A:B of a larger ensemble): merge makes the report and the bootstrap.
bool shard_of(const Scene& scene, std::span<const ReplicaResult> results) {
  const int first = results.empty() ? 0 : results.front().index;
  return first != 0 || first + static_cast<int>(results.size()) != scene.run.replicas;
}

// The files this process wrote directly in DIR (serial/bytes.hpp keeps the list).
std::vector<std::string> reports_files_written(const std::string& dir) {
  return files_written_in(dir);
}

// `names` without repeats, in order, only those DIR now holds (a checkpoint is gone, say).
std::vector<std::string> existing_unique(const std::string& dir,
                                         const std::vector<std::string>& names) {
  std::vector<std::string> out;
  for (const auto& n : names) {
    std::error_code ec;
    if (std::find(out.begin(), out.end(), n) == out.end() &&
        fs::symlink_status(fs::path(dir) / n, ec).type() != fs::file_type::not_found && !ec)
      out.push_back(n);
  }
  return out;
}

// summary.json alone (the completion marker), after replicas.bin and scene.toml.
analysis::Summary write_shard_files(const std::string& dir, const analysis::Summary& summary) {
  try {
    reports::write_summary_json(dir, summary);
  } catch (const std::exception& e) {
    throw std::runtime_error(std::string(e.what()) + "; kept: " + dir + "/replicas.bin and " + dir +
                             "/scene.toml (`roughgas merge` reads them)");
  }
  return summary;
}

}  // namespace

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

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

std::vector<std::pair<std::string, std::string>> point_assignments(
    const std::vector<std::string>& point) {
  std::vector<std::pair<std::string, std::string>> out;
  for (const auto& s : point) {
    const auto eq = s.find('=');
    out.emplace_back(s.substr(0, eq), s.substr(eq + 1));
  }
  return out;
}

SweepPlan sweep_plan(const std::vector<std::pair<std::string, std::vector<std::string>>>& vary) {
  // A key may be a comma-separated tuple varied together ("a,b=1:2,3:4" zips a and b), e.g.
  // f_dr and T_dr at fixed H_dr = f_dr T_dr for the driving-frequency check.
  SweepPlan plan;
  for (const auto& [key, vals] : vary) {
    SweepAxis a;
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
    plan.axes.push_back(std::move(a));
  }
  return plan;
}

analysis::Summary summarize_run(const RunRequest& req, std::span<const ReplicaResult> results) {
  const Scene& scene = req.scene;
  const std::string& dir = req.dir;
  analysis::AnalysisOptions ao = req.analysis ? *req.analysis : analysis::AnalysisOptions{};
  ao.threads = thread_count(req);
  ao.bootstrap_resamples = scene.observe.bootstrap;
  ao.interrupt = &stop_flag(req);
  const bool shard = shard_of(scene, results);
  if (shard) ao.bootstrap_resamples = ao.toys = 0;  // merge does them over all replicas
  const bool quiet = req.quiet || !req.progress || !writer_rank();
  ao.progress = [quiet](std::string_view step, int done, int total) {
    analysis_progress(quiet, step, done, total);
  };
  auto summary = analysis::summarize(scene, results, ao);
  end_progress_line(quiet);
  if (stop_flag(req).load())
    throw Interrupted(dir.empty() ? std::string("interrupted during the analysis")
                                  : "interrupted during the analysis; kept: " + dir +
                                        "/replicas.bin and " + dir + "/scene.toml (`roughgas " +
                                        "report " + dir + "` finishes the folder)");
  if (shard) {
    // Say why there is no bootstrap: this is a part of an ensemble, not a small one.
    for (auto& [key, o] : summary.observables)
      if (!o.bootstrap && key.rfind("alpha_", 0) == 0 && key.find("paper") == std::string::npos)
        o.method += "; a shard of replicas " + std::to_string(summary.replica_range->first) + ":" +
                    std::to_string(summary.replica_range->second) +
                    ": `roughgas merge` of all shards gives the bootstrap error";
  }
  if (req.analysis)
    summary.analysis =
        analysis::AnalysisRecord{ao.bootstrap_resamples, ao.toys, ao.fit_window, ao.fit_method};
  return summary;
}

bool writer_rank() {
#ifdef ROUGHGAS_MPI
  return mpi::world_rank() == 0;
#else
  return true;
#endif
}

Scene load_scene(const SceneSource& src, const std::vector<std::string>& extra) {
  std::vector<std::string> overrides = src.sets;
  if (src.replicas) overrides.push_back("run.replicas=" + std::to_string(*src.replicas));
  if (src.seed) overrides.push_back("run.seed=" + std::to_string(*src.seed));
  overrides.insert(overrides.end(), extra.begin(), extra.end());
  Scene scene = src.path.empty() ? parse_scene_string(src.toml, overrides, src.name)
                                 : parse_scene_file(src.path, overrides);
  analysis::resolve_initial_state(scene);
  return scene;
}

int default_threads() {
#ifdef ROUGHGAS_MPI
  if (distributed()) return mpi::default_threads();  // the node's cores shared by its ranks
#endif
  return fitting::default_thread_count();
}

int thread_count(const RunRequest& req) {
  return req.threads > 0 ? req.threads : default_threads();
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

analysis::Summary write_outputs(const RunRequest& req, std::span<const ReplicaResult> results,
                                const analysis::Cost& cost) {
  const Scene& scene = req.scene;
  const std::string& dir = req.dir;
  // The replica results first: once replicas.bin and scene.toml are there, `roughgas report
  // DIR` rebuilds everything else, so a full disk or a signal during the analysis loses no
  // simulation.
  const auto t_saving = Clock::now();
  const std::string fingerprint = scene_fingerprint(scene);
  const int first = results.empty() ? 0 : results.front().index;
  std::error_code ec;
  const bool checkpoint = !dir.empty() && fs::exists(dir + "/checkpoint.bin", ec);
  try {
    if (!dir.empty()) {
      write_text_atomic(dir + "/scene.toml", scene_to_toml(scene));
      save_results(dir + "/replicas.bin", fingerprint, first, first + int(results.size()), results);
    }
  } catch (const std::exception& e) {
    throw std::runtime_error(std::string(e.what()) + "; kept: " +
                             (checkpoint ? dir + "/checkpoint.bin (resume from it)"
                                         : std::string("nothing of this run")));
  }
  const auto t_analyse = Clock::now();
  analysis::Summary summary;
  if (req.summarized) {
    summary = *req.summarized;
  } else {
    summary = summarize_run(req, results);
  }
  summary.cost = cost;
  summary.cost.analyse_s += seconds_since(t_analyse);
  // The total so far: the ensemble, saving replicas.bin and the analysis; the report follows.
  summary.cost.wall_s = cost.wall_s + seconds_since(t_saving);
  if (dir.empty()) return summary;  // no folder: the caller keeps the numbers
  fs::remove(dir + "/checkpoint.bin", ec);
  if (shard_of(scene, results)) return write_shard_files(dir, summary);
  return write_run_files(dir, summary, results, req.figures, &stop_flag(req),
                         !req.quiet && req.progress && writer_rank());
}

analysis::Summary write_run_files(const std::string& dir, const analysis::Summary& summary,
                                  std::span<const ReplicaResult> results, bool figures,
                                  const std::atomic<bool>* interrupt, bool show_progress) {
  const std::atomic<bool>& stop = interrupt ? *interrupt : g_interrupt;
  // A signal during the report: no completion marker over figures it may have cut short.
  const auto check_stop = [&] {
    if (stop.load())
      throw Interrupted("interrupted during the report; kept: " + dir + "/replicas.bin and " + dir +
                        "/scene.toml (`roughgas report " + dir + "` finishes the folder)");
  };
  // The files of an earlier manifest of this folder (`report DIR` rewrites only some of them).
  const auto earlier = reports::manifest_files(dir);
  try {
    const auto t0 = Clock::now();
    reports::write_run_outputs(dir, summary, results);
    check_stop();
    if (show_progress)
      progress_line(false, Phase::figures, figures ? "report.md, report.html" : "report.md", true);
    reports::write_run_report(dir, summary, figures);
    end_progress_line(!show_progress);
    check_stop();
    // The report's time joins the total, and the manifest quotes that total.
    analysis::Summary s = summary;
    s.cost.report_s = seconds_since(t0);
    s.cost.wall_s += s.cost.report_s;
    // Every file of the folder this run made, for `--replace` to remove and nothing else.
    std::vector<std::string> files = earlier.value_or(std::vector<std::string>{});
    for (auto name : reports_files_written(dir)) files.push_back(std::move(name));
    files = existing_unique(dir, files);
    if (std::find(files.begin(), files.end(), "summary.json") == files.end())
      files.push_back("summary.json");  // written next
    reports::update_manifest_cost(dir, s, files);
    // The completion marker, after every other file of the folder (docs/contracts.md).
    reports::write_summary_json(dir, s);
    return s;
  } catch (const Interrupted&) {
    throw;
  } catch (const std::exception& e) {
    check_stop();  // a tool ended by the signal (reports::ToolInterrupted) is an interruption
    throw std::runtime_error(std::string(e.what()) + "; kept: " + dir + "/replicas.bin and " + dir +
                             "/scene.toml (`roughgas report " + dir +
                             "` finishes the folder once there is space)");
  }
}

namespace {

// A run growing toward run.target checkpoints like any other: beside the ensemble's
// checkpoint.bin of the batch in progress, growth.bin holds the finished batches' replicas and
// growth.json the batches so far and the one in progress, so `--resume DIR` continues to the
// same replicas and batches as an uninterrupted run.
struct GrowthState {
  std::vector<int> batches;  // replicas after each finished batch
  int next = 0;              // the batch in progress ends there
  int predicted_replicas = 0;
  double predicted_cpu_s = 0;
  analysis::Cost cost;
};

void save_growth(const std::string& dir, const std::string& fingerprint, const GrowthState& g,
                 std::span<const ReplicaResult> finished) {
  nlohmann::json j;
  j["batches"] = g.batches;
  j["next"] = g.next;
  j["predicted_replicas"] = g.predicted_replicas;
  j["predicted_cpu_s"] = g.predicted_cpu_s;
  j["cost"] = {{"wall_s", g.cost.wall_s},
               {"cpu_s", g.cost.cpu_s},
               {"collisions", g.cost.collisions},
               {"simulate_s", g.cost.simulate_s},
               {"analyse_s", g.cost.analyse_s}};
  if (!finished.empty())
    save_results(dir + "/growth.bin", fingerprint, 0, static_cast<int>(finished.size()), finished);
  write_text_atomic(dir + "/growth.json", j.dump(2) + "\n");
}

// The state save_growth wrote, checked against the scene (its fingerprint) and itself; throws
// InputError naming the file otherwise.
GrowthState load_growth(const std::string& dir, const std::string& fingerprint, int cap,
                        std::vector<ReplicaResult>& finished) {
  const std::string path = dir + "/growth.json";
  GrowthState g;
  try {
    const auto j = reports::read_json(path);
    g.batches = j.at("batches").get<std::vector<int>>();
    g.next = j.at("next").get<int>();
    g.predicted_replicas = j.value("predicted_replicas", 0);
    g.predicted_cpu_s = j.value("predicted_cpu_s", 0.0);
    const auto& c = j.at("cost");
    g.cost.wall_s = c.value("wall_s", 0.0);
    g.cost.cpu_s = c.value("cpu_s", 0.0);
    g.cost.collisions = c.value("collisions", std::uint64_t{0});
    g.cost.simulate_s = c.value("simulate_s", 0.0);
    g.cost.analyse_s = c.value("analyse_s", 0.0);
  } catch (const std::exception& e) {
    throw InputError("--resume: " + path + " cannot be read: " + InputError::one_line(e.what()));
  }
  const int done = g.batches.empty() ? 0 : g.batches.back();
  bool ok = g.next > done && g.next <= cap;
  for (std::size_t i = 0; ok && i < g.batches.size(); ++i)
    ok = g.batches[i] > (i ? g.batches[i - 1] : 0);
  if (!ok) throw InputError("--resume: " + path + " holds an impossible batch plan");
  if (done > 0) {
    SavedResults saved;
    try {
      saved = load_results(dir + "/growth.bin");
    } catch (const std::exception& e) {
      throw InputError("--resume: " + dir + "/growth.bin cannot be read: " + e.what());
    }
    if (saved.fingerprint != fingerprint || saved.first != 0 || saved.last != done)
      throw InputError("--resume: " + dir +
                       "/growth.bin is not the finished batches of this scene");
    finished = std::move(saved.results);
  }
  return g;
}

// run.target: replicas [0, n) in batches, each batch continuing where the last stopped (replica
// k keeps its stream), summarised after each until every target is met or run.max_replicas.
RunOutcome grow_into(const RunRequest& req) {
  const Scene& scene = req.scene;
  const int cap = std::max(scene.run.max_replicas, scene.run.replicas);
  const int threads = thread_count(req);
  Scene batch_scene = scene;
  batch_scene.run.replicas = cap;
  std::vector<ReplicaResult> all;
  analysis::Cost cost;
  analysis::TargetOutcome outcome;
  analysis::Summary summary;
  RunRequest current = req;  // the ensemble so far (run.replicas = n)
  current.summarized = nullptr;
  const std::string fingerprint = scene_fingerprint(batch_scene);
  const auto& cp = req.checkpoint;
  const bool checkpointing = !req.dir.empty() && (cp.on_signal || cp.every_s > 0);
  int n = std::min(scene.run.replicas, cap);
  std::string resume_from = req.resume_from;
  if (!resume_from.empty()) {
    const GrowthState g =
        load_growth(fs::path(resume_from).parent_path().string(), fingerprint, cap, all);
    outcome.batches = g.batches;
    outcome.predicted_replicas = g.predicted_replicas;
    outcome.predicted_cpu_s = g.predicted_cpu_s;
    cost = g.cost;
    n = g.next;
    current.scene.run.replicas = static_cast<int>(all.size());
  }
  for (;;) {
    EnsembleOptions o = ensemble_options(req);
    o.first = static_cast<int>(all.size());
    o.last = n;
    o.fingerprint = fingerprint;
    if (checkpointing) {
      o.checkpoint_every_s = cp.every_s;
      o.checkpoint_path = cp.path.empty() ? req.dir + "/checkpoint.bin" : cp.path;
      save_growth(req.dir, fingerprint,
                  {outcome.batches, n, outcome.predicted_replicas, outcome.predicted_cpu_s, cost},
                  all);
    }
    if (req.progress) o.on_progress = EnsembleProgress(req.quiet, scene, n - o.first, threads);
    if (!req.quiet)
      std::fprintf(stderr, "replicas %d..%d of at most %d (run.target)\n", o.first, n - 1, cap);
    EnsembleRun run = run_ensemble(batch_scene, o, resume_from);
    resume_from.clear();
    if (run.interrupted || stop_flag(req).load()) {
      RunOutcome out;
      out.interrupted = true;
      // checkpoint.bin, growth.bin and growth.json: `--resume DIR` continues the growth.
      if (run.interrupted && checkpointing && all.empty()) return out;
      if (all.empty() || req.dir.empty()) {
        out.checkpoint_error = "the first batch of a run growing toward run.target was not done";
        return out;
      }
      // The finished batches are an ensemble of their own: scene.toml (run.replicas = those
      // replicas) and replicas.bin, from which `roughgas report DIR` finishes the folder.
      try {
        write_text_atomic(req.dir + "/scene.toml", scene_to_toml(current.scene));
        save_results(req.dir + "/replicas.bin", scene_fingerprint(current.scene), 0,
                     static_cast<int>(all.size()), all);
        out.kept = std::to_string(all.size()) + " finished replicas in " + req.dir +
                   "/replicas.bin and " + req.dir + "/scene.toml (`roughgas report " + req.dir +
                   "` finishes the folder with them)";
        if (run.interrupted && checkpointing)
          out.kept += ", and " + req.dir + "/checkpoint.bin (the same command with --resume " +
                      req.dir + " continues growing toward run.target)";
      } catch (const std::exception& e) {
        out.checkpoint_error = e.what();
      }
      return out;
    }
    const auto c = cost_of(run);
    cost.wall_s += c.wall_s;
    cost.simulate_s += c.simulate_s;
    cost.prepare_s += c.prepare_s;
    cost.cpu_s += c.cpu_s;
    cost.collisions += c.collisions;
    for (auto& r : run.results) all.push_back(std::move(r));
    outcome.batches.push_back(n);
    current.scene.run.replicas = n;
    current.first = 0;
    current.last = n;
    const auto t0 = Clock::now();
    summary = summarize_run(current, all);
    cost.analyse_s += seconds_since(t0);
    cost.wall_s += seconds_since(t0);
    // Each target at the current ensemble; the replicas it needs if error ∝ replicas^-1/2.
    const auto check = analysis::check_targets(scene.run.target, summary, n);
    outcome.targets = check.items;
    if (outcome.batches.size() == 1) {
      outcome.predicted_replicas = static_cast<int>(std::min<double>(std::ceil(check.need), 1e9));
      outcome.predicted_cpu_s = cost.cpu_s / n * outcome.predicted_replicas;
    }
    if (check.all_met) {
      outcome.stopped_by = "every target met";
      break;
    }
    if (n >= cap) {
      outcome.stopped_by = "run.max_replicas = " + std::to_string(cap) + " reached";
      break;
    }
    n = analysis::next_batch(check.need, n, threads, cap);
  }
  if (!req.dir.empty()) {
    std::error_code ec;
    fs::remove(req.dir + "/growth.json", ec);
    fs::remove(req.dir + "/growth.bin", ec);
  }
  current.summarized = &summary;
  summary.target = outcome;
  RunOutcome out;
  out.summary = write_outputs(current, all, cost);
  if (req.results_out) *req.results_out = std::move(all);
  return out;
}

}  // namespace

RunOutcome run_into(const RunRequest& req) {
  const Scene& scene = req.scene;
  const std::string& dir = req.dir;
  const int first = req.first, last = req.last_replica();
  // Resuming a run that grows toward run.target: its folder holds growth.json beside the
  // checkpoint.
  std::error_code gec;
  const bool growth_resume =
      !req.resume_from.empty() &&
      fs::exists(fs::path(req.resume_from).parent_path() / "growth.json", gec);
  bool grow = req.grow && !scene.run.target.empty() && first == 0 && last == scene.run.replicas &&
              (req.resume_from.empty() || growth_resume) && !req.finished;
#ifdef ROUGHGAS_MPI
  grow = grow && !distributed();
#endif
  // Refused as bad input before the ensemble allocates its result slots (the byte figure).
  check_memory(scene, std::min(thread_count(req), std::max(last - first, 1)),
               std::max(last - first, 0));
  // Said even with --quiet, before anything runs: a run of days looks like a hang otherwise.
  const auto long_run = long_run_warning(scene, std::max(last - first, 0), thread_count(req));
  if (long_run && writer_rank()) std::fprintf(stderr, "roughgas: warning: %s\n", long_run->c_str());
  // The estimate line counts collisions only: after the warning (kicks, crossings) it would
  // contradict it.
  if (!long_run && !req.quiet && req.progress && writer_rank())
    std::fprintf(stderr, "%s\n", estimate_line(scene, last - first, thread_count(req)).c_str());
  if (grow) return grow_into(req);
  EnsembleOptions o = ensemble_options(req);
  o.first = first;
  o.last = last;
  const auto& cp = req.checkpoint;
  if ((cp.on_signal || cp.every_s > 0) && (!dir.empty() || !cp.path.empty())) {
    o.checkpoint_every_s = cp.every_s;
    o.checkpoint_path = cp.path.empty() ? dir + "/checkpoint.bin" : cp.path;
  }
  o.fingerprint = scene_fingerprint(scene);
  if (req.progress)
    o.on_progress = EnsembleProgress(req.quiet, scene, last - first, thread_count(req));

  EnsembleRun run;
#ifdef ROUGHGAS_MPI
  if (distributed()) {
    auto d =
        mpi::run_distributed({{&scene, first, last, o.fingerprint, dir, req.rerun_command}}, o);
    if (!d.writer) return {};
    if (!d.complete) throw std::runtime_error(d.failure);
    run = std::move(d.runs[0]);
  } else
#endif
  {
    try {
      run = run_ensemble(scene, o, req.resume_from);
    } catch (const InputError&) {
      throw;
    } catch (const std::runtime_error& e) {
      // Stopped by a signal, and the checkpoint could not be written (full disk): still an
      // interruption, said as such.
      if (stop_flag(req).load() && !o.checkpoint_path.empty()) {
        RunOutcome out;
        out.interrupted = true;
        out.checkpoint_error = e.what();
        return out;
      }
      if (!req.resume_from.empty())
        throw InputError("cannot resume from " + req.resume_from + ": " + e.what());
      throw;
    }
  }
  RunOutcome out;
  if (run.interrupted) {
    out.interrupted = true;
    return out;
  }
  if (req.finished) {
    // The earlier replicas first: the ensemble in replica order, as if run at once.
    std::vector<ReplicaResult> all = *req.finished;
    for (auto& r : run.results) all.push_back(std::move(r));
    auto cost = cost_of(run);
    const auto& f = req.finished_cost;
    cost.wall_s += f.simulate_s, cost.simulate_s += f.simulate_s;
    cost.cpu_s += f.cpu_s, cost.collisions += f.collisions;
    run.results = std::move(all);
    out.summary = write_outputs(req, run.results, cost);
  } else {
    out.summary = write_outputs(req, run.results, cost_of(run));
  }
  if (req.results_out) *req.results_out = std::move(run.results);
  return out;
}

std::optional<analysis::Sweep> run_sweep_into(const SweepRequest& req) {
  const SweepPlan& plan = req.plan;
  const std::string& dir = req.dir;
  const RunRequest& base = req.point;
  // Validate every point before running any (bad input: nothing written).
  const auto points = sweep_points(plan);
  const auto names = point_directories(points);
  std::vector<Scene> scenes;
  for (const auto& p : points) {
    std::vector<std::string> ov = plan.base;
    ov.insert(ov.end(), p.begin(), p.end());
    // The sets apply first in load_scene; applied again after the point, they win.
    if (plan.sets_win) ov.insert(ov.end(), req.source.sets.begin(), req.source.sets.end());
    scenes.push_back(load_scene(req.source, ov));
  }
  // Every point must fit in memory before any runs (bad input otherwise: nothing written).
  for (const auto& sc : scenes)
    check_memory(sc, std::min(thread_count(base), sc.run.replicas), sc.run.replicas);
  OutputFolder folder;
  // Every point's folder is locked like the sweep's own for the whole sweep: a command started
  // meanwhile in one of them is refused, and a folder another command completed is no point
  // of this sweep (refused, naming it, before anything of it is written).
  std::vector<OutputFolder> point_folders;
  if (writer_rank()) {
    if (plan.claim) {
      folder = claim_output_folder(dir, *plan.claim);
    } else {
      prepare_output_dir(dir);
    }
    ClaimOptions pc;
    if (plan.claim) pc.holder = plan.claim->holder;
    pc.paper = plan.claim && plan.claim->paper;
    for (const auto& name : names)
      point_folders.push_back(claim_output_folder(dir + "/" + name, pc));
  }
  std::vector<EnsembleRun> distributed_runs;
#ifdef ROUGHGAS_MPI
  // Under mpirun all points x replicas form one pool, so no rank idles between points.
  if (distributed()) {
    EnsembleOptions o = ensemble_options(base);
    o.checkpoint_every_s = base.checkpoint.every_s;
    std::vector<mpi::Job> jobs;
    for (std::size_t k = 0; k < scenes.size(); ++k) {
      const auto& sc = scenes[k];
      const std::string pdir = dir + "/" + names[k];
      if (writer_rank()) prepare_output_dir(pdir);
      jobs.push_back({&sc, 0, sc.run.replicas, scene_fingerprint(sc), pdir,
                      req.rerun_command ? req.rerun_command(points[k]) : std::string()});
    }
    o.on_progress = EnsembleProgress(base.quiet, scenes.front(), 0, o.threads);
    auto d = mpi::run_distributed(jobs, o);
    if (!d.writer) return analysis::Sweep{};
    if (!d.complete) throw std::runtime_error(d.failure);
    distributed_runs = std::move(d.runs);
  }
#endif
  analysis::Sweep sweep;
  sweep.version = ::roughgas::version();
  sweep.scene_path = req.source.label();
  for (const auto& a : plan.axes) sweep.vary.push_back(a.keys);
  for (std::size_t k = 0; k < points.size(); ++k) {
    const std::string& name = names[k];
    const std::string pdir = dir + "/" + name;
    prepare_output_dir(pdir);
    if (!base.quiet) {
      std::string label;
      for (const auto& s : points[k]) label += (label.empty() ? "" : " ") + s;
      std::fprintf(stderr, "%spoint %zu/%zu: %s\n", plan.label.c_str(), k + 1, points.size(),
                   label.c_str());
    }
    analysis::SweepPoint point;
    RunRequest preq = base;
    preq.scene = scenes[k];
    preq.dir = pdir;
    preq.first = 0;
    preq.last = -1;
    if (distributed_runs.empty()) {
      auto out = run_into(preq);
      if (out.interrupted) {
        std::fprintf(stderr, "roughgas: interrupted during point %zu; finished points are in %s\n",
                     k, dir.c_str());
        return std::nullopt;
      }
      point.summary = std::move(out.summary);
    } else {
      const auto& run = distributed_runs[k];
      point.summary = write_outputs(preq, run.results, cost_of(run));
    }
    point.values = point_assignments(points[k]);
    point.directory = name;
    sweep.points.push_back(std::move(point));
  }
  // sweep.csv and the report, then sweep.json: the sweep's completion marker. A signal during
  // the report leaves no marker (the points stay; `roughgas report DIR` needs sweep.json, so
  // the sweep is rerun with --replace).
  const std::string stopped = "interrupted during the sweep's report; the points are in " + dir;
  if (stop_flag(base).load()) throw Interrupted(stopped);
  reports::write_sweep_outputs(dir, sweep);
  if (stop_flag(base).load()) {
    std::error_code ec;
    fs::remove(dir + "/sweep.json", ec);
    throw Interrupted(stopped);
  }
  return sweep;
}

void print_summary_line(const analysis::Summary& s, const std::string& dir) {
  std::ostringstream o;
  bool systematic = false;
  for (const char* k : {"T_tr", "T_rot", "R", "collision_rate", "alpha_omega", "alpha_v"}) {
    const auto* obs = s.find(k);
    if (!obs) continue;
    // A fitted exponent shows its fit-range systematic as a second bracket, in the same digits
    // (analysis::text_with_systematic, as summary.json's text_with_systematic).
    const bool with_systematic = obs->text_with_systematic && !obs->text_with_systematic->empty();
    o << "  " << k << " = " << (with_systematic ? *obs->text_with_systematic : obs->text);
    if (const auto g = analysis::goodness_of_fit(s, k)) o << "  [" << g->text << "]";
    o << "\n";
    systematic = systematic || with_systematic;
  }
  if (systematic)
    o << "  (alpha: first bracket statistical, a bootstrap over (replica, time-block) units with "
         "a replica-jackknife floor; second the fit-range systematic, the spread of alpha over "
         "fit ranges "
      << analysis::kFitRangeWindows << ")\n";
  for (const char* k : {"alpha_omega", "alpha_v"})
    if (const auto g = s.find(k) ? analysis::goodness_of_fit(s, k) : std::nullopt; g && g->rejected)
      o << "  " << k << ": " << g->rejected_sentence << "\n";
  for (const auto& f : s.replica_failures)
    o << "  replica " << f.replica << " failed: " << f.status << "\n";
  // The verdict, one short line per tested observable; the whole text is summary.json's
  // steady_state.detail and the report's.
  for (const auto& line : steady_state_lines(s.steady_state)) o << "  " << line << "\n";
  if (s.homogeneity)
    o << "  homogeneous cooling state: " << s.homogeneity->verdict << " (" << s.homogeneity->detail
      << ")\n";
  std::cout << o.str() << closing_line(s, dir) << "\n";
}

std::string closing_line(const analysis::Summary& s, const std::string& dir) {
  if (s.replica_range)  // a shard: no bootstrap, no report; merge makes them
    return "shard of replicas " + std::to_string(s.replica_range->first) + ":" +
           std::to_string(s.replica_range->second) + " in " + dir +
           "/ (summary.json, replicas.bin, scene.toml; `roughgas merge OUT SHARD...` of all "
           "shards makes the report)";
  std::error_code ec;
  const bool html = fs::exists(dir + "/report.html", ec);
  return "results in " + dir + "/ (summary.json, report.md" +
         (html ? ", report.html)" : "; figures and report.html: roughgas report " + dir + ")");
}

void install_signal_handlers() {
  // sigaction, unconditionally: a roughgas started with SIGINT ignored (a background job of a
  // shell) still stops cleanly on it; SIGHUP (a closed terminal) is a stop like SIGTERM.
  struct sigaction sa {};
  sa.sa_handler = on_signal;
  sigemptyset(&sa.sa_mask);
  sa.sa_flags = SA_RESTART;
  for (int sig : {SIGINT, SIGTERM, SIGHUP}) sigaction(sig, &sa, nullptr);
  reports::set_tool_interrupt(&g_interrupt);  // gnuplot and pandoc are ended on a signal
}

const std::atomic<bool>& stop_requested() {
  return g_interrupt;
}

void throw_if_stopped(const std::string& phase) {
  if (g_interrupt.load()) throw Interrupted("interrupted during " + phase);
}

}  // namespace roughgas::app
