#include "app/commands.hpp"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <sstream>
#include <type_traits>
#include <variant>

#include "analysis/initial_state.hpp"
#include "app/cli_requests.hpp"
#include "app/output_dir.hpp"
#include "app/runner.hpp"
#include "ensemble/ensemble.hpp"
#include "reports/gnuplot.hpp"
#include "reports/report.hpp"
#include "reports/summary_json.hpp"
#include "reports/theory_table.hpp"
#include "scene/input_error.hpp"
#include "scene/keys.hpp"
#include "scene/parser.hpp"
#include "serial/bytes.hpp"
#ifdef ROUGHGAS_MPI
#include "ensemble/mpi/mpi_ensemble.hpp"
#endif

namespace roughgas::app {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

// The first scene key whose value differs between a and b, as "KEY = A (label_a) against B
// (label_b)"; empty when every key agrees. Says why two runs cannot be one ensemble.
std::string scene_difference(const Scene& a, const std::string& label_a, const Scene& b,
                             const std::string& label_b) {
  const auto text = [](const KeyValue& v) {
    return std::visit(
        [](const auto& x) {
          using T = std::decay_t<decltype(x)>;
          if constexpr (std::is_same_v<T, std::string>)
            return x;
          else
            return json(x).dump();
        },
        v);
  };
  for (const auto& k : scene_keys()) {
    if (k.is_table()) continue;
    const bool pa = key_present(a, k), pb = key_present(b, k);
    if (!pa && !pb) continue;
    const std::string va = pa ? text(k.field.get(a)) : "absent",
                      vb = pb ? text(k.field.get(b)) : "absent";
    if (va != vb)
      return std::string(k.key) + " = " + va + " (" + label_a + ") against " + vb + " (" + label_b +
             ")";
  }
  return {};
}

// The name a resolved scene's text (scene.toml, a fingerprint) gives in its header line:
// # roughgas scene "NAME", resolved ...
std::string recorded_name(const std::string& fingerprint) {
  if (const auto a = fingerprint.find('"'); a != std::string::npos && a < 40)
    if (const auto b = fingerprint.find("\", resolved", a + 1); b != std::string::npos)
      return fingerprint.substr(a + 1, b - a - 1);
  return "scene";
}

// `run [SCENE] --resume DIR --replicas N` on a finished run of n < N replicas: runs only
// replicas n..N-1 and analyses all N in DIR, the bits of an N-replica run made at once.
int grow_finished_run(const CommandLine& cl) {
  const std::string dir = cl.resume;
  if (!cl.out.empty() && !(fs::exists(cl.out) && fs::equivalent(cl.out, dir)))
    throw InputError("--resume " + dir + " --out " + cl.out +
                     ": a finished run grows in its own folder (leave out --out)");
  SavedResults saved;
  try {
    saved = load_results(dir + "/replicas.bin");
  } catch (const std::exception& e) {
    throw InputError("--resume " + dir + ": " + dir + "/replicas.bin cannot be read: " + e.what());
  }
  const int n = saved.last;
  if (saved.first != 0)
    throw InputError("--resume " + dir + ": it holds the shard " + std::to_string(saved.first) +
                     ":" + std::to_string(saved.last) + " (combine shards with `roughgas merge`)");
  if (!cl.replicas || cl.replica_range || *cl.replicas <= n)
    throw InputError("--resume " + dir + ": the run there is finished (" + std::to_string(n) +
                     " replicas, no checkpoint.bin); --replicas N with N > " + std::to_string(n) +
                     " grows it to N replicas");
  Scene scene = parse_scene_string(saved.fingerprint, {}, recorded_name(saved.fingerprint));
  analysis::resolve_initial_state(scene);
  if (!cl.scene.empty() || !cl.sets.empty() || cl.seed) {
    // A scene (or override) given must be the folder's: only run.replicas may change.
    SceneSource src = scene_source(cl);
    if (src.path.empty()) src.toml = saved.fingerprint, src.name = scene.name;
    Scene given = load_scene(src);
    given.run.replicas = n;
    if (const auto d = scene_difference(given, cl.scene.empty() ? "--set" : cl.scene, scene,
                                        dir + "/scene.toml");
        !d.empty())
      throw InputError("--resume " + dir + ": " + d +
                       "; only run.replicas may change when a run grows");
  }
  scene.run.replicas = *cl.replicas;
  analysis::Cost done;
  try {
    const auto before = reports::summary_from_json(
        json::parse(read_text_file(dir + "/summary.json", std::size_t{1} << 30)));
    scene.name = before.scene.name;
    scene.source_path = before.scene.source_path;
    done = before.cost;
  } catch (const std::exception&) {
    for (const auto& r : saved.results) done.cpu_s += r.cpu_s;  // name and cost informational
  }
  done.collisions = 0;
  for (const auto& r : saved.results) done.collisions += r.collisions_total;
  ClaimOptions claim;
  claim.resume = dir;
  OutputFolder folder = claim_output_folder(dir, cl, claim);
  reports::start_probing_tools();
  RunRequest req = run_request(cl, scene);
  req.dir = dir;
  req.first = n;
  req.last = scene.run.replicas;
  req.finished = &saved.results;
  req.finished_cost = done;
  req.grow = false;
  // No checkpoint: an interruption leaves the folder's finished run as it was.
  req.checkpoint.on_signal = false;
  req.checkpoint.every_s = 0;
  if (!cl.quiet)
    std::fprintf(stderr, "growing %s from %d to %d replicas (replicas %d..%d)\n", dir.c_str(), n,
                 scene.run.replicas, n, scene.run.replicas - 1);
  const RunOutcome out = run_into(req);
  if (out.interrupted) {
    std::fprintf(stderr, "roughgas: interrupted; %s still holds its finished %d-replica run\n",
                 dir.c_str(), n);
    return kExitInterrupted;
  }
  if (!cl.quiet) print_summary_line(out.summary, dir);
  return out.summary.replica_failures.empty() ? kExitOk : kExitFailure;
}

}  // namespace

int run_command(const CommandLine& cl) {
  if (!cl.resume.empty() && !fs::exists(cl.resume + "/checkpoint.bin") &&
      fs::exists(cl.resume + "/summary.json") && fs::exists(cl.resume + "/replicas.bin"))
    return grow_finished_run(cl);
  if (cl.scene.empty())
    throw InputError("--resume " + cl.resume +
                     ": continuing a checkpoint needs the SCENE it was run with");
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
  if (dir.empty()) dir = !cl.resume.empty() ? cl.resume : "runs/" + safe_stem(scene.name);
  std::string resume_from;
  if (!cl.resume.empty()) {
    resume_from = cl.resume + "/checkpoint.bin";
    if (!fs::exists(resume_from))
      throw InputError("--resume " + cl.resume + ": no checkpoint.bin there");
#ifdef ROUGHGAS_MPI
    if (mpi::world_size() > 1)
      throw InputError(
          "--resume continues a single-process run: run it without mpirun (an "
          "MPI run saves finished replicas as shards in DIR/partial instead)");
#endif
  }
  OutputFolder folder;
  if (writer_rank()) {
    ClaimOptions claim;
    // (The checkpoint of --resume is consumed: replaced by this run's own checkpoints in its
    // folder, or read from another folder than --out.)
    claim.inputs = {cl.scene};
    claim.resume = cl.resume;
    claim.replace = cl.replace;
    folder = claim_output_folder(dir, cl, claim);
  }
  // A whole ensemble ends in a report (a shard does not): its tools are asked for meanwhile.
  if (writer_rank() && first == 0 && last == scene.run.replicas) reports::start_probing_tools();
  RunOutcome out;
  try {
    RunRequest req = run_request(cl, scene);
    req.dir = dir;
    req.first = first;
    req.last = last;
    req.resume_from = resume_from;
    out = run_into(req);
  } catch (const InputError&) {
    // Bad input leaves nothing behind, not even the folder this call made.
    folder.abandon();
    throw;
  }
  if (!writer_rank()) return kExitOk;
  if (out.interrupted) {
    if (!out.kept.empty()) {
      std::fprintf(stderr, "roughgas: interrupted; kept: %s\n", out.kept.c_str());
      return kExitInterrupted;
    }
    if (!out.checkpoint_error.empty()) {
      std::fprintf(stderr,
                   "roughgas: interrupted; the checkpoint could not be written (%s); nothing of "
                   "this run is kept\n",
                   InputError::one_line(out.checkpoint_error).c_str());
      return kExitInterrupted;
    }
    std::fprintf(stderr,
                 "roughgas: interrupted; checkpoint written to %s/checkpoint.bin; continue with: "
                 "%s\n",
                 dir.c_str(), resume_command(cl, dir).c_str());
    return kExitInterrupted;
  }
  if (!cl.quiet) print_summary_line(out.summary, dir);
  // A failed replica is named on the console even with --quiet (summary.json has the rest).
  if (cl.quiet)
    for (const auto& f : out.summary.replica_failures)
      std::fprintf(stderr, "roughgas: replica %d failed: %s\n", f.replica, f.status.c_str());
  return out.summary.replica_failures.empty() ? kExitOk : kExitFailure;
}

namespace {

// The folder a re-fit writes into, beside the run's own results (never over them):
// DIR/refit_-4_4, DIR/refit_all_least-squares, ... named by the window and the method.
std::string refit_folder(const std::string& dir, const CommandLine& cl) {
  std::string name = "refit";
  if (cl.fit_window) {
    for (const double x : {cl.fit_window->first, cl.fit_window->second}) {
      char buf[32];
      std::snprintf(buf, sizeof buf, "_%g", x);
      name += buf;
    }
  } else {
    name += "_all";
  }
  if (cl.fit_method && *cl.fit_method != analysis::fit_method_name(analysis::FitMethod::likelihood))
    name += "_" + *cl.fit_method;
  return dir + "/" + name;
}

// Reads replicas.bin and scene.toml of a run folder and analyses them again: when its
// summary.json is missing (a full disk stopped the run after its replicas were saved), writing
// the rest of the folder; or to re-fit the exponents (report --fit-range/--fit-method), writing
// a folder of its own beside the run's results (refit_folder). Returns the folder written.
std::string rebuild_run_folder(const std::string& dir, const CommandLine& cl) {
  SavedResults saved;
  try {
    saved = load_results(dir + "/replicas.bin");
  } catch (const std::exception& e) {
    throw InputError("report " + dir + ": no summary.json, and " + dir +
                     "/replicas.bin cannot be read: " + e.what());
  }
  // replicas.bin records the resolved scene as scene.toml's text: the two must agree.
  std::string text;
  try {
    text = read_text_file(dir + "/scene.toml", std::size_t{1} << 26);
  } catch (const std::exception&) {
  }
  if (text != saved.fingerprint)
    throw InputError("report " + dir + ": " + dir + "/scene.toml is not the scene of " + dir +
                     "/replicas.bin");
  // The name, as the header line of scene.toml gives it: # roughgas scene "NAME", ...
  std::string name = "scene";
  if (const auto a = saved.fingerprint.find('"'); a != std::string::npos && a < 40)
    if (const auto b = saved.fingerprint.find("\", resolved", a + 1); b != std::string::npos)
      name = saved.fingerprint.substr(a + 1, b - a - 1);
  Scene scene = parse_scene_string(saved.fingerprint, {}, name);
  scene.source_path = dir + "/scene.toml";
  analysis::resolve_initial_state(scene);
  const std::string out = cl.refit ? refit_folder(dir, cl) : dir;
  analysis::Cost cost;
  for (const auto& r : saved.results) cost.cpu_s += r.cpu_s, cost.collisions += r.collisions_total;
  analysis::AnalysisOptions ao;
  std::optional<analysis::Summary> before;  // the run's own summary, when there is one
  if (fs::exists(dir + "/summary.json")) {
    try {
      before = reports::summary_from_json(
          json::parse(read_text_file(dir + "/summary.json", std::size_t{1} << 30)));
      cost = before->cost;
      if (before->analysis) ao.toys = before->analysis->toys;
      // The scene's source stays the one the run recorded (a re-fit is of the same run).
      if (!before->scene.source_path.empty()) scene.source_path = before->scene.source_path;
    } catch (const std::exception&) {
      before.reset();  // its cost is informational only
    }
  }
  if (cl.fit_window) {
    const double range = scene.observe.range;
    if (cl.fit_window->first < -range || cl.fit_window->second > range)
      throw InputError("--fit-range: the window must lie within the histograms' [-" +
                       std::to_string(range) + ", " + std::to_string(range) +
                       "] (observe.range of " + dir + "/scene.toml)");
    ao.fit_window = cl.fit_window;
  }
  if (cl.fit_method) ao.fit_method = *analysis::fit_method_from_name(*cl.fit_method);
  ao.threads = cl.threads ? *cl.threads : default_threads();
  ao.bootstrap_resamples = scene.observe.bootstrap;
  ao.interrupt = &stop_requested();
  const auto t0 = std::chrono::steady_clock::now();
  auto summary = analysis::summarize(scene, saved.results, ao);
  throw_if_stopped("the analysis of " + dir + "/replicas.bin (nothing in " + dir + " changed)");
  if (cl.refit || (before && before->analysis))
    summary.analysis =
        analysis::AnalysisRecord{ao.bootstrap_resamples, ao.toys, ao.fit_window, ao.fit_method};
  summary.cost = cost;
  summary.cost.analyse_s = seconds_since(t0);
  summary.cost.wall_s = summary.cost.simulate_s + summary.cost.analyse_s;
  if (out != dir) prepare_output_dir(out);
  write_run_files(out, summary, saved.results);
  return out;
}

}  // namespace

int theory_command(const CommandLine& cl) {
  if (cl.vary.empty()) {
    if (!cl.out.empty())
      throw InputError("theory --out " + cl.out +
                       " needs --vary KEY=V1,V2,... (without it the theory is printed as JSON)");
    const Scene scene = load_scene(cl);
    std::cout << reports::theory_json(analysis::theory_for(scene)).dump(2) << "\n";
    return kExitOk;
  }
  // A table for theory curves: every point is checked before anything is written.
  const SweepPlan plan = sweep_plan_of(cl);
  reports::TheoryTable table;
  table.scene_path = cl.scene;
  for (const auto& a : plan.axes) table.vary.push_back(a.keys);
  for (const auto& p : sweep_points(plan)) {
    const Scene scene = load_scene(cl, p);
    if (table.points.empty()) table.scene_name = scene.name, table.seed = scene.run.seed;
    reports::TheoryPoint point;
    point.values = point_assignments(p);
    point.theory = analysis::theory_for(scene);
    table.points.push_back(std::move(point));
  }
  const std::string dir =
      cl.out.empty() ? "runs/theory-" + safe_stem(fs::path(cl.scene).stem().string()) : cl.out;
  ClaimOptions claim;
  claim.inputs = {cl.scene};
  claim.replace = cl.replace;
  // A table of the theory is cheap to make again and was asked for: an earlier one is replaced
  // (another run in the folder still needs --replace).
  claim.own_files = {"theory.csv", "theory.json"};
  OutputFolder folder = claim_output_folder(dir, cl, claim);
  reports::write_theory_table(dir, table);
  if (!cl.quiet)
    std::cout << "mean-field theory at " << table.points.size() << " points in " << dir
              << "/ (theory.csv, theory.json)\n";
  return kExitOk;
}

int merge_command(const CommandLine& cl) {
  if (cl.shards.empty()) throw InputError("merge needs at least one shard directory");
  std::vector<std::pair<SavedResults, std::string>> shards;  // with its directory
  std::string fingerprint;
  analysis::Cost cost;
  std::optional<Scene> recorded;  // as the first shard recorded it (name and source included)
  for (const auto& d : cl.shards) {
    try {
      shards.emplace_back(load_results(d + "/replicas.bin"), d);
    } catch (const std::exception& e) {
      throw InputError("shard " + d + ": " + e.what());
    }
    if (fingerprint.empty()) fingerprint = shards.back().first.fingerprint;
    if (shards.back().first.fingerprint != fingerprint) {
      // Name the key: run.replicas differs for a shard of a larger ensemble than the first's.
      std::string why;
      try {
        why = scene_difference(parse_scene_string(shards.back().first.fingerprint, {}, "shard"), d,
                               parse_scene_string(fingerprint, {}, "shard"), cl.shards[0]);
      } catch (const std::exception&) {
      }
      throw InputError("shard " + d + " was run with another scene than " + cl.shards[0] +
                       (why.empty() ? std::string(" (another scene or seed)") : ": " + why) +
                       (why.rfind("run.replicas", 0) == 0
                            ? "; the shards of one ensemble share run.replicas (to grow a "
                              "finished run: roughgas run --resume DIR --replicas N)"
                            : ""));
    }
    try {
      const auto s = reports::summary_from_json(
          json::parse(read_text_file(d + "/summary.json", std::size_t{1} << 30)));
      if (!recorded) recorded = s.scene;
      cost.wall_s += s.cost.wall_s;
      cost.cpu_s += s.cost.cpu_s;
      cost.prepare_s += s.cost.prepare_s;
    } catch (const std::exception&) {
      // cost, name and source are informational only
    }
  }
  Scene scene = parse_scene_string(fingerprint, {}, "merged");
  std::stable_sort(shards.begin(), shards.end(),
                   [](const auto& a, const auto& b) { return a.first.first < b.first.first; });
  const auto range = [](const SavedResults& s) {
    return std::to_string(s.first) + ":" + std::to_string(s.last);
  };
  std::vector<ReplicaResult> all;
  int expect = 0;
  for (std::size_t i = 0; i < shards.size(); ++i) {
    auto& [s, d] = shards[i];
    if (s.first < expect)
      throw InputError("shards overlap: " + shards[i - 1].second + " has replicas " +
                       range(shards[i - 1].first) + " and " + d + " has replicas " + range(s) +
                       " (each replica must come from one shard)");
    if (s.first > expect)
      throw InputError("shards do not cover replicas " + std::to_string(expect) + ":" +
                       std::to_string(s.first) + " (a gap before " + d + ", which has replicas " +
                       range(s) + "); run them with --replicas " + std::to_string(expect) + ":" +
                       std::to_string(s.first));
    for (auto& r : s.results) all.push_back(std::move(r));
    expect = s.last;
  }
  if (expect != scene.run.replicas)
    throw InputError("shards cover replicas 0:" + std::to_string(expect) + " of " +
                     std::to_string(scene.run.replicas) +
                     "; run the missing ones with --replicas " + std::to_string(expect) + ":" +
                     std::to_string(scene.run.replicas));
  const std::string dir = cl.out;
  ClaimOptions claim;
  for (const auto& d : cl.shards)
    claim.inputs.insert(claim.inputs.end(), {d + "/replicas.bin", d + "/summary.json"});
  claim.replace = cl.replace;
  OutputFolder folder = claim_output_folder(dir, cl, claim);
  for (const auto& r : all) cost.collisions += r.collisions_total;
  analysis::resolve_initial_state(scene);
  if (recorded) {
    scene.name = recorded->name;
    scene.source_path = recorded->source_path;
  }
  RunRequest req = run_request(cl, scene);
  req.dir = dir;
  const auto summary = write_outputs(req, all, cost);
  if (!cl.quiet) print_summary_line(summary, dir);
  return kExitOk;
}

int report_command(const CommandLine& cl) {
  const std::string dir = cl.dir;
  if (cl.refit && (!fs::exists(dir + "/replicas.bin") || !fs::exists(dir + "/scene.toml")))
    throw InputError("report " + dir +
                     " --fit-range/--fit-method: re-fits one run folder (its replicas.bin and "
                     "scene.toml); for a sweep or the paper, re-fit a point's folder");
  const bool rebuild = !fs::exists(dir + "/summary.json") && fs::exists(dir + "/replicas.bin") &&
                       fs::exists(dir + "/scene.toml");
  if (!fs::exists(dir + "/summary.json") && !fs::exists(dir + "/sweep.json") &&
      !fs::exists(dir + "/paper.json") && !fs::exists(dir + "/cost.json") && !rebuild)
    throw InputError("report " + dir +
                     ": no summary.json, sweep.json, cost.json or paper.json there");
  ClaimOptions claim;
  claim.check_previous = false;  // the folder's own run is what the report is made from
  OutputFolder folder = claim_output_folder(dir, cl, claim);
  if (cl.refit) {
    const std::string out = rebuild_run_folder(dir, cl);
    std::cout << "re-fitted from the saved histograms of " << dir << " into " << out
              << "/ (summary.json, report.md); " << dir << "/ keeps the default fit\n";
    return kExitOk;
  }
  if (rebuild && !fs::exists(dir + "/sweep.json") && !fs::exists(dir + "/paper.json") &&
      !fs::exists(dir + "/cost.json")) {
    rebuild_run_folder(dir, cl);
    std::cout << "run folder completed from replicas.bin in " << dir << "/ (summary.json, "
              << "report.md)\n";
    return kExitOk;
  }
  throw_if_stopped("the report of " + dir);
  try {
    reports::write_report(dir);
  } catch (const reports::MalformedResult& e) {
    throw InputError("report " + dir + ": " + e.what());
  } catch (const reports::ToolInterrupted& e) {
    throw Interrupted(std::string(e.what()) + "; " + dir + " is as it was before");
  }
  // Cut short by a signal, its figures may be missing: said, with exit 4.
  throw_if_stopped("the report of " + dir + " (rerun `roughgas report " + dir + "`)");
  if (const auto failed = reports::take_figure_failures(); !failed.empty())
    throw std::runtime_error("report " + dir + ": figure " + failed[0] +
                             (failed.size() > 1
                                  ? " (and " + std::to_string(failed.size() - 1) + " more)"
                                  : std::string()));
  std::cout << "report rebuilt in " << dir << "/report.md\n";
  return kExitOk;
}

int sweep_command(const CommandLine& cl) {
  if (cl.vary.empty()) throw InputError("sweep needs --vary KEY=V1,V2,...");
  SweepPlan plan = sweep_plan_of(cl);
  const std::string dir =
      cl.out.empty() ? "runs/sweep-" + safe_stem(fs::path(cl.scene).stem().string()) : cl.out;
  SweepPlan checked = plan;
  ClaimOptions claim;
  claim.inputs = {cl.scene};
  claim.replace = cl.replace;
  claim.holder = cl.argv;
  checked.claim = claim;
  if (writer_rank()) reports::start_probing_tools();  // for the report at the end
  const auto sweep = run_sweep_into(sweep_request(cl, checked, dir));
  if (!sweep) return kExitInterrupted;
  if (!writer_rank()) return kExitOk;
  if (!cl.quiet)
    std::cout << "sweep results in " << dir << "/ (sweep.json, sweep.csv, report.md)\n";
  // A point whose replicas failed is a failure of the sweep (exit 3), named on the console.
  int failed_points = 0;
  for (std::size_t k = 0; k < sweep->points.size(); ++k) {
    const auto& p = sweep->points[k];
    const auto& f = p.summary.replica_failures;
    if (f.empty()) continue;
    ++failed_points;
    std::string values;
    for (const auto& [key, v] : p.values) values += (values.empty() ? "" : " ") + key + "=" + v;
    std::fprintf(stderr, "roughgas: point %zu (%s, %s/): %zu of %d replicas failed%s: %s\n", k,
                 values.c_str(), (dir + "/" + p.directory).c_str(), f.size(), p.summary.replicas,
                 int(f.size()) >= p.summary.replicas ? " (no estimate)" : "",
                 InputError::one_line(f.front().status).c_str());
  }
  return failed_points ? kExitFailure : kExitOk;
}

}  // namespace roughgas::app
