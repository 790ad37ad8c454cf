#include "app/paper.hpp"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <sstream>
#include <tuple>

#include "analysis/paper_record.hpp"
#include "analysis/version.hpp"
#include "app/cli_requests.hpp"
#include "app/commands.hpp"
#include "app/output_dir.hpp"
#include "app/runner.hpp"
#include "reports/gnuplot.hpp"
#include "reports/report.hpp"
#include "reports/run_outputs.hpp"
#include "reports/summary_json.hpp"
#include "scene/input_error.hpp"
#include "scene/parser.hpp"
#include "serial/bytes.hpp"

namespace roughgas::app {

namespace fs = std::filesystem;

analysis::Summary run_point_into(RunRequest req) {
  prepare_output_dir(req.dir);
  req.first = 0;
  req.last = -1;
  req.progress = false;              // paper and cost print a line per point instead
  req.checkpoint.on_signal = false;  // nothing resumes a part of paper or cost
  req.checkpoint.every_s = 0;
  req.figures = false;  // paper's and cost's own reports draw them
  auto out = run_into(req);
  if (out.interrupted)
    throw Interrupted("interrupted during " + req.dir +
                      ": the study is incomplete (rerun it with --replace)");
  return std::move(out.summary);
}

namespace {

struct Plan {
  std::string mode;
  int N = 1024, replicas = 8, samples = 200;
  double equilibrate = 200, sample = 1000;
  int bootstrap = 200, toys = 20;
  // Full mode: each point starts with `replicas` and grows until these errors are met (the
  // paper's: α to 0.06, T and R to about 1 %), at most to max_replicas.
  std::vector<std::string> targets;
  int max_replicas = 0;
  std::vector<std::string> r;                            // Fig. 2
  std::vector<std::string> r_t;                          // Fig. 4 (simulated)
  std::vector<std::pair<std::string, std::string>> fdr;  // (f_dr, T_dr), H_dr = 100
};

Plan make_plan(bool quick, bool allow_tiny = true) {
  Plan p;
  const char* env = allow_tiny ? std::getenv("ROUGHGAS_PAPER_PLAN") : nullptr;
  p.r = {"0.99", "0.9", "0.7", "0.5", "0.3", "0.1", "0.01", "1e-4"};
  p.r_t = {"-0.8", "-0.5", "0", "0.4", "0.8", "1"};
  p.fdr = {{"1", "100"}, {"3", "33.333333333333333"},
           {"10", "10"}, {"30", "3.3333333333333333"},
           {"100", "1"}, {"1000", "0.1"}};
  if (env && std::string(env) == "tiny") {
    // Seconds, for the end-to-end test: every file, few numbers.
    p.mode = "tiny (test)";
    p.N = 196, p.replicas = 3, p.samples = 40, p.equilibrate = 40, p.sample = 80;
    p.bootstrap = 30, p.toys = 0;
    p.r = {"0.9", "0.1", "1e-4"};
    p.r_t = {"0", "1"};
    p.fdr = {{"10", "10"}, {"100", "1"}};
  } else if (quick) {
    p.mode = "quick";
  } else {
    p.mode = "full";
    p.N = 11025, p.replicas = 8, p.equilibrate = 500, p.sample = 2000;
    p.bootstrap = 1999, p.toys = 100;
    p.targets = {"T_tr=1%", "T_rot=1%", "R=1%", "alpha_omega=0.06", "alpha_v=0.06"};
    p.max_replicas = 32;
  }
  return p;
}

// The plan's size and statistics, applied to the shipped paper scenes (ν = 0.34, q = 0.4,
// r = 0.1, r_t = 1, t_c = 1e-5, H_dr = f_dr T_dr = 100 with f_dr = 10, comparable to the
// steady-state collision rate of ≈ 6 per particle per unit time at r = 0.1).
std::vector<std::string> plan_overrides(const Plan& p) {
  const auto g17 = [](double x) {
    char buf[40];
    std::snprintf(buf, sizeof buf, "%.17g", x);
    return std::string(buf);
  };
  std::vector<std::string> o = {"system.N=" + std::to_string(p.N),
                                "run.replicas=" + std::to_string(p.replicas),
                                "run.equilibrate=" + g17(p.equilibrate),
                                "run.sample=" + g17(p.sample),
                                "run.samples=" + std::to_string(p.samples),
                                "observe.bootstrap=" + std::to_string(p.bootstrap)};
  if (!p.targets.empty()) {
    std::string list;
    for (const auto& t : p.targets) list += (list.empty() ? "\"" : ", \"") + t + "\"";
    o.push_back("run.target=[" + list + "]");
    o.push_back("run.max_replicas=" + std::to_string(p.max_replicas));
  }
  return o;
}

// A shipped scene: ROUGHGAS_SCENES (environment) or the build's scenes folder.
std::string shipped_scene(const std::string& file) {
  const char* env = std::getenv("ROUGHGAS_SCENES");
  std::string dir = env && *env ? std::string(env) : std::string(ROUGHGAS_SCENES_DIR);
  // An installed roughgas finds them in PREFIX/share/roughgas/scenes next to PREFIX/bin.
  std::error_code ec;
  const auto installed =
      fs::read_symlink("/proc/self/exe", ec).parent_path().parent_path() / "share/roughgas/scenes";
  if (!(env && *env) && !fs::exists(dir + "/" + file) && !ec && fs::exists(installed / file))
    dir = installed.string();
  const std::string path = dir + "/" + file;
  if (!fs::exists(path))
    throw InputError("paper needs the shipped scene " + path +
                     " (set ROUGHGAS_SCENES to the folder that holds paper-*.toml)");
  return path;
}

// The TC model keeps inelastic collapse away from r <= 0.1 (and from r_t < 1 at r = 0.1);
// t_c = 1e-5 is below 1e-4 of the mean free time (about 0.16 at H_dr = 100).
std::string tc_for(const std::string& r) {
  return std::stod(r) <= 0.1 ? "1e-5" : "0";
}

double planned_collisions(const Plan& p, int runs) {
  return double(runs) * p.replicas * (p.equilibrate + p.sample) * p.N / 2.0;
}

}  // namespace

int paper_command(const CommandLine& cl_in) {
  const auto t0 = std::chrono::steady_clock::now();
  const Plan plan = make_plan(cl_in.quick);
  const std::string dir = cl_in.out;
  ClaimOptions claim;
  claim.replace = cl_in.replace;
  OutputFolder folder = claim_output_folder(dir, cl_in, claim);
  prepare_output_dir(dir + "/scenes");
  reports::start_probing_tools();  // for the paper's report at the end
  analysis::AnalysisOptions ao;
  ao.bootstrap_resamples = plan.bootstrap;
  ao.toys = plan.toys;

  CommandLine cl = cl_in;
  const auto point = [&](Scene scene, const std::string& pdir) {
    RunRequest req = run_request(cl, std::move(scene));
    req.dir = pdir;
    req.analysis = ao;
    return run_point_into(std::move(req));
  };
  // Each part starts from its shipped scene, copied into DIR/scenes for the record.
  const auto scene_file = [&](const std::string& name) {
    const std::string path = dir + "/scenes/" + name;
    std::ifstream in(shipped_scene(name));
    std::ostringstream text;
    text << in.rdbuf();
    write_text_atomic(path, text.str());
    cl.scene = path;
  };
  const auto overrides = plan_overrides(plan);
  analysis::PaperRecord pj;
  pj.version = ::roughgas::version();
  pj.mode = plan.mode;
  std::ostringstream desc;
  desc << "Mode " << plan.mode << ": N = " << plan.N << ", ν = 0.34, q = 0.4, " << plan.replicas
       << " replicas per point"
       << (plan.targets.empty() ? std::string()
                                : " to start, grown until the target errors are met (at most " +
                                      std::to_string(plan.max_replicas) + ")")
       << ", " << plan.equilibrate << " collisions per particle discarded, " << plan.sample
       << " sampled; driving f_dr = 10, T_dr = 10 (H_dr = 100; f_dr is comparable "
       << "to the collision rate). The paper used N = 11025; --quick uses a smaller N, so "
          "finite-size effects and larger errors are expected there. Bootstrap: "
       << plan.bootstrap << " resamples over replicas.";
  pj.description = desc.str();
  pj.analysis = "bootstrap resamples " + std::to_string(plan.bootstrap) + ", toys " +
                std::to_string(plan.toys);
  if (!plan.targets.empty()) {
    std::string list;
    for (const auto& t : plan.targets) list += (list.empty() ? "" : ", ") + t;
    pj.targets = list;
    pj.first_batch = plan.replicas;
    pj.max_replicas = plan.max_replicas;
  }
  double sim_wall = 0;  // wall seconds of the ensembles themselves (the rest is analysis)
  const auto run_sweep = [&](const std::vector<std::string>& keys,
                             const std::vector<std::vector<std::string>>& values,
                             const std::string& part) {
    SweepPlan sp;
    sp.axes = {{keys, values}};
    sp.base = overrides;
    sp.sets_win = true;
    sp.label = "  " + dir + "/" + part + " ";
    SweepRequest sr = sweep_request(cl, sp, dir + "/" + part);
    sr.point.analysis = ao;
    sr.point.progress = false;
    sr.point.checkpoint.on_signal = false;
    sr.point.checkpoint.every_s = 0;
    sr.point.figures = false;
    const auto sweep = run_sweep_into(sr);
    if (!sweep)
      throw Interrupted(
          "interrupted: the paper is incomplete (no paper.json; rerun it with --replace)");
    for (const auto& p : sweep->points) sim_wall += p.summary.cost.simulate_s;
  };
  const auto say = [&](const std::string& s) {
    if (!cl.quiet) std::fprintf(stderr, "paper: %s\n", s.c_str());
  };

  // Figs. 1 and 3: one run at r = 0.1, r_t = 1.
  say("Figs. 1 and 3 (r = 0.1, r_t = 1)");
  scene_file("paper-fig1.toml");
  {
    std::vector<std::string> ov = overrides;
    ov.insert(ov.end(), cl.sets.begin(), cl.sets.end());
    sim_wall += point(load_scene(cl, ov), dir + "/fig1-fig3").cost.simulate_s;
    pj.parts["fig1_fig3"] = "fig1-fig3";
  }
  // Fig. 2: r from 0.99 to 1e-4 at r_t = 1 (t_c varied with r).
  say("Fig. 2 (r sweep)");
  scene_file("paper-fig2.toml");
  {
    std::vector<std::vector<std::string>> v;
    for (const auto& r : plan.r) v.push_back({r, tc_for(r)});
    run_sweep({"collision.r", "collision.tc"}, v, "fig2");
    pj.parts["fig2"] = "fig2";
    pj.fig2_note =
        "Points with r <= 0.1 (and Figs. 1, 3, 4) use the TC model with t_c = 1e-5 against "
        "inelastic collapse; its share of collisions is tc_fraction in each "
        "point's summary.";
  }
  // Fig. 4: r_t at r = 0.1; r_t = -1 has no steady state and is not run.
  say("Fig. 4 (r_t sweep)");
  scene_file("paper-fig4.toml");
  {
    std::vector<std::vector<std::string>> v;
    for (const auto& rt : plan.r_t) v.push_back({rt});
    run_sweep({"collision.r_t"}, v, "fig4");
    pj.parts["fig4"] = "fig4";
    pj.not_simulated = {{-1,
                         "no steady state: at r_t = −1 rotation decouples (B = C = 0), T_rot "
                         "grows without bound while T_tr cools (Haff); mean-field R is infinite"}};
  }
  // Driving frequency at fixed H_dr = 100.
  say("driving-frequency check");
  scene_file("fdr-sensitivity.toml");
  {
    std::vector<std::vector<std::string>> v;
    for (const auto& [f, T] : plan.fdr) v.push_back({f, T});
    run_sweep({"driving.rotational.f_dr", "driving.rotational.T_dr"}, v, "fdr");
    pj.parts["fdr"] = "fdr";
  }
  // Beyond the paper: the structure and dynamics of the r = 0.1 point against
  // elastic smooth disks (equilibrium hard disks) at the same nu.
  say("beyond the paper (structure at r = 0.1 and of elastic disks)");
  for (const auto& [file, part, key] :
       {std::tuple{"beyond-r0.1.toml", "beyond-r0.1", "beyond_r01"},
        std::tuple{"beyond-elastic.toml", "beyond-elastic", "beyond_elastic"}}) {
    scene_file(file);
    std::vector<std::string> ov = overrides;
    ov.insert(ov.end(), cl.sets.begin(), cl.sets.end());
    sim_wall += point(load_scene(cl, ov), dir + "/" + part).cost.simulate_s;
    pj.parts[key] = part;
  }
  const double wall = seconds_since(t0);
  pj.wall_s = wall;
  const int runs = 3 + int(plan.r.size() + plan.r_t.size() + plan.fdr.size());
  pj.planned_collisions = planned_collisions(plan, runs);
  if (plan.mode != "full") {
    // Full plan: same points, N = 11025, its first batch of replicas, 2500 collisions per
    // particle.
    Plan full = make_plan(false, false);
    full.r = plan.r, full.r_t = plan.r_t, full.fdr = plan.fdr;
    // Simulation scales with collisions, the analysis with resamples x replicas.
    const double ratio = planned_collisions(full, runs) / planned_collisions(plan, runs);
    const double aratio =
        double(full.bootstrap) * full.replicas / (double(plan.bootstrap) * plan.replicas);
    const double est = ratio * sim_wall + aratio * std::max(0.0, wall - sim_wall);
    char buf[400];
    std::snprintf(buf, sizeof buf,
                  "full mode (N = 11025, %d replicas per point unless a target error needs "
                  "more, 2500 collisions per particle, up to 1999 resamples): %.3g times the "
                  "collisions of this run; at this run's pace (%.0f s simulating, %.0f s "
                  "analysing) about %.2g h of wall time with the same threads (larger N runs "
                  "somewhat slower per collision)",
                  full.replicas, ratio, sim_wall, std::max(0.0, wall - sim_wall), est / 3600.0);
    pj.full_run_estimate_s = est;
    pj.full_run_estimate = buf;
  }
  pj.caveats = std::string(
      "Units and conventions follow docs/physics.md: H_dr = f_dr T_dr with kicks of variance "
      "T_dr/q (normalised figures do not depend on it). The paper quotes α from a "
      "least-squares fit (alpha_*_paper_fit here); roughgas' default is the unbiased Poisson "
      "likelihood fit (alpha_*). tc_fraction is the share of collisions the TC model made "
      "elastic in the normal direction; where it is large (r_t < 0 at r = 0.1, r <= 0.01) the "
      "results depend on t_c, which `roughgas cost` prices. α is quoted as "
      "value(statistical)(fit-range systematic), the systematic over the windows |x| ≤ 2, 3, 4, "
      "5, 6σ and the full range. The paper's α_ω = 1.92(6) is reached by a core fit (|x| ≤ 2σ) "
      "of time-uniform snapshots (demo, f_dr = 100: 1.844(5)) but not by the full-range fit "
      "(1.70); its α_v = 1.41(6) by the kurtosis (1.43) and by no fit window (1.74 in the "
      "core, 1.54 over the full range). The pair comes from the full-range fit only on "
      "snapshots right after a kick at f_dr ≈ 0.1 Ω "
      "(scenes/paper-after-kick.toml, N = 1024, 16 replicas: α_ω = 1.957(5)(44), α_v from the "
      "kurtosis 1.43, likelihood fit 1.5420(27)(2033)); there the snapshots' R is about 6.8 "
      "(T_rot = 113.6(5), T_tr = 16.60(11) in the first eighth of the kick interval) against "
      "the paper's R near mean field (3.43), which only the time average (3.522(5)) matches. "
      "So the paper's α and its R cannot come from one way of sampling (docs/paper.md).");
  throw_if_stopped("the paper's report (no paper.json written)");
  reports::write_paper_report(dir, pj);
  throw_if_stopped("the paper's report (no paper.json written)");
  // The completion marker, after every other file of the folder.
  write_text_atomic(dir + "/paper.json", reports::to_json(pj).dump(2) + "\n");
  if (!cl.quiet)
    std::cout << "paper (" << plan.mode << ") done in " << static_cast<int>(wall) << " s: " << dir
              << "/report.md, " << dir << "/report.html\n";
  return kExitOk;
}

}  // namespace roughgas::app
