#include "app/cli_requests.hpp"

#include <cstdio>

#include "app/output_dir.hpp"

namespace roughgas::app {

SceneSource scene_source(const CommandLine& cl) {
  SceneSource src;
  src.path = cl.scene;
  src.sets = cl.sets;
  src.replicas = cl.replicas;
  src.seed = cl.seed;
  return src;
}

Scene load_scene(const CommandLine& cl, const std::vector<std::string>& extra) {
  return load_scene(scene_source(cl), extra);
}

RunRequest run_request(const CommandLine& cl, Scene scene) {
  RunRequest req;
  req.scene = std::move(scene);
  req.threads = cl.threads.value_or(0);
  req.quiet = cl.quiet;
  req.checkpoint.every_s = cl.checkpoint_every;
#ifdef ROUGHGAS_MPI
  req.rerun_command = rerun_command(cl, {});
#endif
  return req;
}

SweepRequest sweep_request(const CommandLine& cl, SweepPlan plan, const std::string& dir) {
  SweepRequest req;
  req.source = scene_source(cl);
  req.plan = std::move(plan);
  req.dir = dir;
  req.point = run_request(cl, Scene{});
#ifdef ROUGHGAS_MPI
  req.rerun_command = [cl](const std::vector<std::string>& point) {
    return rerun_command(cl, point);
  };
#endif
  return req;
}

SweepPlan sweep_plan_of(const CommandLine& cl) {
  return sweep_plan(cl.vary);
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

}  // namespace roughgas::app
