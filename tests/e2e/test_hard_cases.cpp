// The hard-case suite: every scene in scenes/hard/ through the real executable, at
// reduced size (--set), with its verdict. Each run must finish in bounded time (a hang is killed
// and fails), write a summary without NaN/null anywhere, and lose no replica. Overlaps: a Debug
// or sanitizer build checks every collision for overlap and a replica that finds one fails
// (listed in replica_failures, which these tests require empty); in Release the engine tests
// cover it. Label "hard": the sanitizer configuration (scripts/quickstart.sh test) runs these.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <map>

#include "tests/e2e/cli_harness.hpp"
#include "tests/e2e/hard/run_exe.hpp"

namespace roughgas::testing {
namespace {

using nlohmann::json;

const std::string kHard = std::string(ROUGHGAS_SOURCE_DIR) + "/scenes/hard/";

struct SceneRun {
  ExeResult exe;
  json summary;  // null when no summary.json was written
  std::string dir;
};

// `roughgas run scenes/hard/NAME.toml` into a fresh folder, with the suite's reductions:
// 2 threads, 20 bootstrap resamples (the fits are the slow part), then `extra`.
SceneRun run_hard(const ScratchDir& d, const std::string& name, std::vector<std::string> extra,
                  const std::string& tag = "", double timeout_s = 240) {
  SceneRun r;
  r.dir = d / (name + tag);
  std::vector<std::string> args = {
      "run",   kHard + name + ".toml", "--quiet", "--threads", "2", "--out", r.dir,
      "--set", "observe.bootstrap=20"};
  for (const auto& e : extra) args.push_back(e);
  ExeOptions o;
  o.timeout_s = timeout_s;
  r.exe = run_exe(args, o);
  if (std::filesystem::exists(r.dir + "/summary.json"))
    r.summary = json::parse(read_text(r.dir + "/summary.json"));
  return r;
}

std::vector<std::string> sets(std::initializer_list<const char*> kv) {
  std::vector<std::string> v;
  for (const char* s : kv) v.insert(v.end(), {"--set", s});
  return v;
}

std::string describe(const SceneRun& r) {
  return "exit " + std::to_string(r.exe.code) + (r.exe.timed_out ? " (TIMED OUT)" : "") +
         " after " + std::to_string(r.exe.seconds) + " s\nstderr: " + r.exe.err +
         (r.summary.is_null() ? std::string("\n(no summary.json)")
                              : "\nreplica_failures: " + r.summary["replica_failures"].dump() +
                                    "\nsteady_state: " + r.summary["steady_state"].dump());
}

// Finished, exit 0, every replica ok, nothing non-finite anywhere in the summary.
void expect_clean(const SceneRun& r) {
  ASSERT_FALSE(r.exe.timed_out) << describe(r);
  ASSERT_EQ(r.exe.code, 0) << describe(r);
  ASSERT_TRUE(r.summary.is_object()) << describe(r);
  EXPECT_TRUE(r.summary["replica_failures"].empty()) << describe(r);
  const auto bad = non_finite(r.summary);
  for (const auto& b : bad) ADD_FAILURE() << "non-finite in summary.json: " << b;
  for (const char* k : {"T_tr", "collision_rate", "dissipation_rate"})
    EXPECT_TRUE(r.summary["observables"].contains(k)) << k << "\n" << describe(r);
}

double val(const SceneRun& r, const char* key) {
  const auto& o = r.summary["observables"];
  if (!o.contains(key)) {
    ADD_FAILURE() << "observable " << key << " missing";
    return NAN;
  }
  return o[key]["value"].get<double>();
}

double err(const SceneRun& r, const char* key) {
  const auto& o = r.summary["observables"];
  if (!o.contains(key) || !o[key].contains("error")) return 0.0;
  return o[key]["error"].get<double>();
}

bool reached(const SceneRun& r) {
  return r.summary["steady_state"]["reached"].get<bool>();
}

double theory(const SceneRun& r, const char* key) {
  return r.summary["theory"][key].get<double>();
}

// ---------------------------------------------------------------------------------------
// r = 1e-4

TEST(HardCases, NearlyInelasticWithTcModel) {
  ScratchDir d("hard-tc");
  const auto r = run_hard(d, "r1e-4-tc", sets({"system.N=256"}));
  expect_clean(r);
  ASSERT_TRUE(r.summary["observables"].contains("tc_fraction")) << describe(r);
  const double f = val(r, "tc_fraction");
  EXPECT_GT(f, 0.01);
  EXPECT_LT(f, 0.40);
  EXPECT_TRUE(reached(r)) << describe(r);
  // Rough disks at r -> 0: R -> 3.45 (docs/physics.md); the TC model moves it by ~5 %.
  EXPECT_NEAR(val(r, "R"), 3.45, 0.15 * 3.45);
}

TEST(HardCases, NearlyInelasticWithoutTcFinishesOrIsStoppedByTheGuard) {
  ScratchDir d("hard-notc");
  // The scene's own size (N = 1024, 2 replicas): collapse is likelier in a bigger system.
  const auto r = run_hard(d, "r1e-4-no-tc", {}, "", 120);
  ASSERT_FALSE(r.exe.timed_out) << "no collapse guard: the run hangs\n" << describe(r);
  ASSERT_TRUE(r.exe.code == 0 || r.exe.code == 3) << describe(r);
  ASSERT_TRUE(r.summary.is_object()) << describe(r);
  for (const auto& b : non_finite(r.summary)) ADD_FAILURE() << "non-finite: " << b;
  if (r.exe.code == 0) {
    EXPECT_TRUE(r.summary["replica_failures"].empty()) << describe(r);
    EXPECT_GT(val(r, "T_tr"), 0.0);
  } else {
    ASSERT_FALSE(r.summary["replica_failures"].empty()) << describe(r);
    for (const auto& f : r.summary["replica_failures"]) {
      const auto s = f["status"].get<std::string>();
      EXPECT_NE(s.find("inelastic-collapse guard"), std::string::npos) << s;
      EXPECT_NE(s.find("collision.tc"), std::string::npos) << s;
    }
  }
}

// A numerical failure stays inside its replica: at r = 0.5 nearly smooth disks (r_t = -0.99)
// collapse without the TC model. With this seed and span replica 1 hits the collapse guard
// while replicas 0, 2, 3 finish; the run reports it and still analyses the other three. (The
// trajectory decides which replica collapses: a change of the random streams or of the cell
// grid may need a new seed here; most seeds collapse two or more of the four.)
TEST(HardCases, CollapseGuardStopsOnlyItsReplica) {
  ScratchDir d("hard-iso");
  const auto r = run_hard(d, "almost-smooth",
                          sets({"system.N=256", "collision.r=0.5", "run.equilibrate=5",
                                "run.sample=10", "run.seed=28"}),
                          "", 120);
  ASSERT_FALSE(r.exe.timed_out) << describe(r);
  ASSERT_EQ(r.exe.code, 3) << describe(r);
  ASSERT_TRUE(r.summary.is_object()) << describe(r);
  const auto& fails = r.summary["replica_failures"];
  ASSERT_EQ(fails.size(), 1u) << describe(r);
  EXPECT_EQ(fails[0]["replica"].get<int>(), 1);
  EXPECT_NE(fails[0]["status"].get<std::string>().find("inelastic-collapse guard"),
            std::string::npos)
      << fails[0].dump();
  for (const auto& b : non_finite(r.summary)) ADD_FAILURE() << "non-finite: " << b;
  // The other replicas' results are there.
  for (const char* k : {"T_tr", "T_rot", "R", "collision_rate", "alpha_v"})
    ASSERT_TRUE(r.summary["observables"].contains(k)) << k << "\n" << describe(r);
  EXPECT_NE(r.summary["observables"]["T_tr"]["method"].get<std::string>().find("3 replica"),
            std::string::npos)
      << r.summary["observables"]["T_tr"]["method"];
  EXPECT_GT(val(r, "R"), 1e3);
  EXPECT_NE(r.summary["steady_state"]["detail"].get<std::string>().find("replica_failures"),
            std::string::npos);
  // The report lists the failed replica with its reason, as a sentence, not as JSON.
  const auto md = read_text(r.dir + "/report.md");
  EXPECT_NE(md.find("1 of 4 replicas failed"), std::string::npos) << md;
  EXPECT_NE(md.find("- replica 1: stopped by the inelastic-collapse guard"), std::string::npos)
      << md;
}

// ---------------------------------------------------------------------------------------
// Singular coupling

TEST(HardCases, SmoothDisksHaveNoSteadyState) {
  ScratchDir d("hard-smooth");
  const auto r = run_hard(d, "smooth-driven", sets({"system.N=256"}));
  expect_clean(r);
  EXPECT_FALSE(reached(r)) << describe(r);
  EXPECT_FALSE(r.summary["theory"]["exists"].get<bool>());
  // Rotation decoupled: T_rot grows at exactly H_dr = f_dr T_dr = 10; T_tr cools.
  const double H = 10.0;
  EXPECT_NEAR(val(r, "dT_rot_dt"), H, 4 * err(r, "dT_rot_dt") + 0.03 * H);
  EXPECT_LT(val(r, "dT_tr_dt"), 4 * err(r, "dT_tr_dt"));
  // No collision touches a spin: nothing rotational is dissipated.
  EXPECT_GT(val(r, "R"), 100.0);
}

TEST(HardCases, AlmostSmoothDisksHaveAHugeFiniteR) {
  ScratchDir d("hard-almost");
  const auto r = run_hard(d, "almost-smooth", sets({"system.N=256"}));
  expect_clean(r);
  EXPECT_TRUE(reached(r)) << describe(r);
  const double R = val(r, "R"), R_mf = theory(r, "R");
  EXPECT_GT(R, 1e3);
  EXPECT_TRUE(std::isfinite(R));
  EXPECT_NEAR(R, R_mf, 0.3 * R_mf);
}

TEST(HardCases, ElasticPerfectlyRoughDrivenHasNoSteadyState) {
  ScratchDir d("hard-elastic");
  const auto r = run_hard(d, "elastic-rough-driven", sets({"system.N=256"}));
  expect_clean(r);
  EXPECT_FALSE(reached(r)) << describe(r);
  EXPECT_FALSE(r.summary["theory"]["exists"].get<bool>());
  // Nothing dissipates; the energy per particle T_tr + T_rot/2 rises at the injection rate.
  const double inj = val(r, "injection_rate");
  EXPECT_LE(std::abs(val(r, "dissipation_rate")), 1e-12 * inj);
  const double rise = val(r, "dT_tr_dt") + 0.5 * val(r, "dT_rot_dt");
  const double rise_err = std::hypot(err(r, "dT_tr_dt"), 0.5 * err(r, "dT_rot_dt"));
  EXPECT_NEAR(rise, inj, 4 * std::hypot(rise_err, err(r, "injection_rate")) + 0.05 * inj);
  EXPECT_GT(val(r, "dT_tr_dt"), 0.0);
}

// ---------------------------------------------------------------------------------------
// Density and size

TEST(HardCases, DenseGasFromLatticeNu07) {
  ScratchDir d("hard-dense7");
  const auto r = run_hard(d, "dense-0.7", sets({"system.N=256"}));
  expect_clean(r);
  EXPECT_GT(val(r, "T_tr"), 0.0);
  // Far denser than Enskog's dilute regime, but the collision rate must still exceed ν = 0.34's.
  EXPECT_GT(val(r, "collision_rate") / std::sqrt(val(r, "T_tr")), 1.4995);
}

TEST(HardCases, DenseGasFromLatticeNu08) {
  ScratchDir d("hard-dense8");
  const auto r = run_hard(d, "dense-0.8", sets({"system.N=256"}));
  expect_clean(r);
  EXPECT_GT(val(r, "T_tr"), 0.0);
  EXPECT_GT(val(r, "collision_rate") / std::sqrt(val(r, "T_tr")), 1.4995);
}

TEST(HardCases, DiluteGasNu001) {
  ScratchDir d("hard-dilute");
  const auto r =
      run_hard(d, "dilute-0.01", sets({"system.N=256", "run.equilibrate=20", "run.sample=80"}));
  expect_clean(r);
  // Dilute: Enskog's rate (4/√π) ν g(ν) √T_tr holds well.
  const double nu = 0.01, g = (1 - 7 * nu / 16) / ((1 - nu) * (1 - nu));
  const double enskog = 4 / std::sqrt(M_PI) * nu * g * std::sqrt(val(r, "T_tr"));
  EXPECT_NEAR(val(r, "collision_rate"), enskog, 0.15 * enskog);
}

TEST(HardCases, TwoDisksKeepAnUndampedSpinMode) {
  ScratchDir d("hard-n2");
  const auto r = run_hard(d, "n2", {});
  expect_clean(r);
  // ω1 − ω2 is unchanged by every collision: it random-walks under the kicks and T_rot grows
  // at H_dr/2 = 0.5. No steady state, whatever mean-field theory says.
  EXPECT_FALSE(reached(r)) << describe(r);
  EXPECT_NEAR(val(r, "dT_rot_dt"), 0.5, 4 * err(r, "dT_rot_dt") + 0.1);
}

TEST(HardCases, ThreeDisks) {
  ScratchDir d("hard-n3");
  const auto r = run_hard(d, "n3", {});
  expect_clean(r);
  EXPECT_TRUE(reached(r)) << describe(r);
  EXPECT_NEAR(val(r, "dissipation_rate"), val(r, "injection_rate"),
              4 * std::hypot(err(r, "dissipation_rate"), err(r, "injection_rate")) + 0.02);
}

// ---------------------------------------------------------------------------------------
// Driving frequency and scale

TEST(HardCases, DrivingFarFasterThanCollisions) {
  ScratchDir d("hard-fast");
  const auto r = run_hard(d, "fast-driving", {});
  expect_clean(r);
  EXPECT_TRUE(reached(r)) << describe(r);
  EXPECT_NEAR(val(r, "T_rot"), theory(r, "T_rot"), 0.3 * theory(r, "T_rot"));
  EXPECT_NEAR(val(r, "injection_rate"), 5.0, 4 * err(r, "injection_rate") + 0.05);
}

TEST(HardCases, DrivingFarSlowerThanCollisions) {
  ScratchDir d("hard-slow");
  const auto r = run_hard(d, "slow-driving", sets({"system.N=256"}));
  expect_clean(r);
  EXPECT_TRUE(reached(r)) << describe(r);
  // A periodic (sawtooth) steady state: on average dissipation balances injection H_dr/2.
  EXPECT_NEAR(val(r, "dissipation_rate"), val(r, "injection_rate"),
              4 * std::hypot(err(r, "dissipation_rate"), err(r, "injection_rate")) + 0.25);
  EXPECT_NEAR(val(r, "injection_rate"), 5.0, 4 * err(r, "injection_rate") + 0.25);
}

// Length dimension of each observable in units of T (velocity² ∝ λ: T ∝ λ, a rate ∝ √λ,
// dT/dt and energy rates ∝ λ^(3/2), shapes ∝ 1).
const std::map<std::string, double> kScaling = {{"T_tr", 1.0},
                                                {"T_rot", 1.0},
                                                {"R", 0.0},
                                                {"collision_rate", 0.5},
                                                {"dT_tr_dt", 1.5},
                                                {"dT_rot_dt", 1.5},
                                                {"dissipation_rate", 1.5},
                                                {"injection_rate", 1.5},
                                                {"alpha_omega", 0.0},
                                                {"alpha_v", 0.0},
                                                {"alpha_omega_paper_fit", 0.0},
                                                {"alpha_v_paper_fit", 0.0},
                                                {"kurtosis_omega", 0.0},
                                                {"kurtosis_v", 0.0}};

// T_dr = 1e12 and 1e-12 (f_dr scaled by √λ, see the scenes): T ∝ H_dr^(2/3) = λ, R unchanged,
// against a T_dr = 1, f_dr = 10 run of the same seed. Not bit-identical (λ is not a power of
// 4, so rounding differs and chaos decorrelates the trajectories): within the errors.
TEST(HardCases, HugeAndTinyDrivingScale) {
  ScratchDir d("hard-scale");
  const auto common = sets({"system.N=256"});
  auto with = [&](std::initializer_list<const char*> kv) {
    auto v = common;
    for (const auto& s : sets(kv)) v.push_back(s);
    return v;
  };
  const auto one = run_hard(
      d, "huge-T_dr", with({"driving.rotational.T_dr=1", "driving.rotational.f_dr=10"}), "-unit");
  const auto huge = run_hard(d, "huge-T_dr", common);
  const auto tiny = run_hard(d, "tiny-T_dr", common);
  for (const auto* r : {&one, &huge, &tiny}) expect_clean(*r);
  if (HasFatalFailure()) return;
  for (const auto& [r, lambda] :
       std::vector<std::pair<const SceneRun*, double>>{{&huge, 1e12}, {&tiny, 1e-12}}) {
    SCOPED_TRACE("lambda = " + std::to_string(lambda));
    // H_dr ratio λ^(3/2); T ∝ H_dr^(2/3) = λ.
    const double H1 = 10.0, H = r->summary["scene"]["driving"]["rotational"]["f_dr"].get<double>() *
                                r->summary["scene"]["driving"]["rotational"]["T_dr"].get<double>();
    EXPECT_NEAR(std::pow(H / H1, 2.0 / 3.0) / lambda, 1.0, 1e-9);
    for (const char* k : {"T_tr", "T_rot", "R", "collision_rate", "alpha_v"}) {
      const double p = kScaling.at(k);
      const double ratio = val(*r, k) / val(one, k) / std::pow(lambda, p);
      const double rel = std::hypot(err(*r, k) / val(*r, k), err(one, k) / val(one, k));
      EXPECT_NEAR(ratio, 1.0, 4 * rel + 0.02) << k;
    }
    EXPECT_TRUE(reached(*r)) << describe(*r);
  }
}

// The dynamics is exactly invariant under v -> 2^k v, t -> 2^-k t, T_dr -> 4^k T_dr,
// f_dr -> 2^k f_dr: with powers of two no rounding differs, so every observable of the same
// seed scales by the exact power of two of its dimension (k = ±19: T_dr = 2^±38 ≈ 2.7e11,
// 3.6e-12). Any scale-dependent tolerance or epsilon in the engine or the analysis breaks this.
TEST(HardCases, PowerOfTwoScalingIsExact) {
  ScratchDir d("hard-exact");
  struct Case {
    const char* tag;
    int k;
  };
  std::vector<SceneRun> runs;
  for (const Case c : {Case{"-k0", 0}, Case{"-k19", 19}, Case{"-km19", -19}}) {
    const double T_dr = std::ldexp(1.0, 2 * c.k), f_dr = std::ldexp(10.0, c.k);
    const double T0 = std::ldexp(2.0, 2 * c.k);
    auto num = [](double x) {
      char b[64];
      std::snprintf(b, sizeof b, "%.17g", x);
      return std::string(b);
    };
    std::vector<std::string> extra = {"--set", "system.N=256",
                                      "--set", "driving.rotational.T_dr=" + num(T_dr),
                                      "--set", "driving.rotational.f_dr=" + num(f_dr),
                                      "--set", "initial.T_tr=" + num(T0),
                                      "--set", "initial.T_rot=" + num(T0),
                                      "--set", "run.sample=100",
                                      "--set", "run.samples=50"};
    runs.push_back(run_hard(d, "huge-T_dr", extra, c.tag));
    expect_clean(runs.back());
  }
  if (HasFatalFailure()) return;
  const auto& base = runs[0].summary["observables"];
  for (int i = 1; i <= 2; ++i) {
    const int k = i == 1 ? 19 : -19;
    const auto& obs = runs[static_cast<std::size_t>(i)].summary["observables"];
    for (const auto& [key, p] : kScaling) {
      if (!base.contains(key)) continue;
      ASSERT_TRUE(obs.contains(key)) << key;
      const double expect =
          std::ldexp(base[key]["value"].get<double>(), static_cast<int>(2 * k * p));
      const double got = obs[key]["value"].get<double>();
      EXPECT_NEAR(got, expect, 1e-12 * std::abs(expect)) << key << " at k = " << k;
    }
    EXPECT_EQ(runs[0].summary["steady_state"]["reached"],
              runs[static_cast<std::size_t>(i)].summary["steady_state"]["reached"]);
  }
}

}  // namespace
}  // namespace roughgas::testing
