#include "app/commands.hpp"

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <sstream>

#include "app/runner.hpp"
#include "ensemble/ensemble.hpp"
#include "reports/report.hpp"
#include "reports/summary_json.hpp"
#include "scene/input_error.hpp"
#include "scene/parser.hpp"
#include "serial/bytes.hpp"
#ifdef ROUGHGAS_MPI
#include "ensemble/mpi/mpi_ensemble.hpp"
#endif

namespace roughgas::app {

namespace fs = std::filesystem;
using nlohmann::json;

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
#ifdef ROUGHGAS_MPI
    if (mpi::world_size() > 1)
      throw InputError(
          "--resume continues a single-process run: run it without mpirun (an "
          "MPI run saves finished replicas as shards in DIR/partial instead)");
#endif
  }
  const bool created = !fs::exists(dir);
  if (writer_rank()) prepare_output_dir(dir);
  RunOutcome out;
  try {
    RunOptions opts;
    opts.resume_from = resume_from;
    out = run_into(scene, dir, first, last, cl, opts);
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
  return out.summary.replica_failures.empty() ? kExitOk : kExitFailure;
}

int theory_command(const CommandLine& cl) {
  const Scene scene = load_scene(cl);
  std::cout << reports::theory_json(analysis::theory_for(scene)).dump(2) << "\n";
  return kExitOk;
}

int merge_command(const CommandLine& cl) {
  if (cl.shards.empty()) throw InputError("merge needs at least one shard directory");
  std::vector<SavedResults> shards;
  std::string fingerprint;
  analysis::Cost cost;
  std::optional<Scene> recorded;  // as the first shard recorded it (name and source included)
  for (const auto& d : cl.shards) {
    try {
      shards.push_back(load_results(d + "/replicas.bin"));
    } catch (const std::exception& e) {
      throw InputError("shard " + d + ": " + e.what());
    }
    if (fingerprint.empty()) fingerprint = shards.back().fingerprint;
    if (shards.back().fingerprint != fingerprint)
      throw InputError("shard " + d + " was run with another scene or seed than " + cl.shards[0]);
    try {
      std::ifstream sf(d + "/summary.json");
      const auto s = reports::summary_from_json(json::parse(sf));
      if (!recorded) recorded = s.scene;
      cost.wall_s += s.cost.wall_s;
      cost.cpu_s += s.cost.cpu_s;
    } catch (const std::exception&) {
      // cost, name and source are informational only
    }
  }
  Scene scene = parse_scene_string(fingerprint, {}, "merged");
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
  for (const auto& r : all) cost.collisions += r.collisions_total;
  resolve_initial_state(scene);
  if (recorded) {
    scene.name = recorded->name;
    scene.source_path = recorded->source_path;
  }
  const auto summary = write_outputs(scene, dir, all, cost, cl);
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
  SweepPlan plan;
  for (const auto& [key, vals] : cl.vary) {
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
  const std::string dir =
      cl.out.empty() ? "runs/sweep-" + fs::path(cl.scene).stem().string() : cl.out;
  const auto sweep = run_sweep_into(cl, plan, dir);
  if (!sweep) return kExitInterrupted;
  if (!writer_rank()) return kExitOk;
  if (!cl.quiet)
    std::cout << "sweep results in " << dir << "/ (sweep.json, sweep.csv, report.md)\n";
  return kExitOk;
}

}  // namespace roughgas::app
