// summary.json / sweep.json round trips through the typed Summary / Sweep, and the reports
// rendered from the typed values are the bytes the JSON-based reports wrote (fixtures in
// tests/reports/data: a `run` of scenes/demo.toml and a two-point sweep over collision.r,
// with report files from the code before the typed redesign).
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <functional>
#include <sstream>
#include <string>

#include "analysis/summarize.hpp"
#include "reports/report.hpp"
#include "reports/report_parts.hpp"
#include "reports/summary_json.hpp"
#include "scene/parse.hpp"
#include "serial/bytes.hpp"

namespace fs = std::filesystem;
using nlohmann::json;
using namespace roughgas;
using namespace roughgas::reports;

namespace {

const fs::path kData = fs::path(ROUGHGAS_SOURCE_DIR) / "tests/reports/data";

std::string read_file(const fs::path& p) {
  std::ifstream f(p, std::ios::binary);
  EXPECT_TRUE(f) << "cannot read " << p;
  std::ostringstream o;
  o << f.rdbuf();
  return o.str();
}

json read_json_file(const fs::path& p) {
  return json::parse(read_file(p));
}

// A fresh folder under the build tree for one test.
fs::path scratch(const std::string& name) {
  const fs::path d = fs::temp_directory_path() /
                     ("roughgas-reports-" + name + "-" +
                      std::to_string(::testing::UnitTest::GetInstance()->random_seed()));
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

// The text before `marker` (all of it when absent).
std::string before(const std::string& text, const std::string& marker) {
  return text.substr(0, text.find(marker));
}

}  // namespace

TEST(SummaryJson, RunRoundTripsByteForByte) {
  const json j = read_json_file(kData / "run/summary.json");
  json expected = j;
  expected["schema_version"] = analysis::kSchemaVersion;
  const json back = to_json(summary_from_json(j));
  EXPECT_EQ(back.dump(2), expected.dump(2));
  // Reading a version-2 file again changes nothing.
  EXPECT_EQ(to_json(summary_from_json(back)).dump(2), expected.dump(2));
}

TEST(SummaryJson, SweepRoundTripsByteForByte) {
  const json j = read_json_file(kData / "sweep/sweep.json");
  json expected = j;
  for (auto& p : expected["points"]) p["schema_version"] = analysis::kSchemaVersion;
  const auto sweep = sweep_from_json(j);
  ASSERT_EQ(sweep.points.size(), 2u);
  EXPECT_EQ(sweep.points[1].values,
            (std::vector<std::pair<std::string, std::string>>{{"collision.r", "0.5"}}));
  EXPECT_EQ(sweep.points[1].directory, "point-1");
  EXPECT_EQ(to_json(sweep).dump(2), expected.dump(2));
}

TEST(SummaryJson, TypedValuesAreTheFilesNumbers) {
  const auto s = summary_from_json(read_json_file(kData / "run/summary.json"));
  EXPECT_EQ(s.scene.name, "demo");
  EXPECT_EQ(s.scene.source_path, "scenes/demo.toml");
  EXPECT_EQ(s.replicas, 16);
  EXPECT_FALSE(s.replica_range);
  ASSERT_NE(s.find("alpha_omega"), nullptr);
  ASSERT_TRUE(s.find("alpha_omega")->bootstrap);
  EXPECT_EQ(s.find("alpha_omega")->bootstrap->resamples, 1999);
  EXPECT_EQ(s.find("alpha_omega")->text, "1.6996(19)");
  EXPECT_TRUE(s.find("kurtosis_v")->alpha_from_kurtosis);
  EXPECT_FALSE(s.find("T_tr")->bootstrap);
  ASSERT_EQ(s.fits.count("v"), 1u);
  EXPECT_EQ(s.fits.at("v").alpha_vs_range.size(), 4u);
  EXPECT_TRUE(s.fits.at("v").paper);
  EXPECT_EQ(s.fits.at("v").fit.toys, 100);
  ASSERT_TRUE(s.initial);
  // The resolved start is the scene's (theory's cooling time refers to it).
  EXPECT_EQ(s.scene.model.T_tr0, s.initial->T_tr);
  EXPECT_TRUE(s.theory.driven);
  EXPECT_NEAR(s.theory.prediction.steady.R, 3.4255, 1e-4);
}

TEST(SummaryJson, ShardAndAnalysisRecordRoundTrip) {
  json j = read_json_file(kData / "run/summary.json");
  j["replica_range"] = {4, 8};
  j["replicas"] = 4;
  j["analysis"] = {{"bootstrap_resamples", 200}, {"toys", 0}};
  j["replica_failures"] = {{{"replica", 5}, {"status", "collapse guard"}}};
  j["observables"]["T_tr"].erase("error");
  json expected = j;
  expected["schema_version"] = analysis::kSchemaVersion;
  const auto s = summary_from_json(j);
  EXPECT_EQ(s.replica_range, (std::pair{4, 8}));
  EXPECT_FALSE(s.find("T_tr")->error);
  EXPECT_EQ(to_json(s).dump(2), expected.dump(2));
}

TEST(SummaryJson, MalformedFilesNameTheKey) {
  const json good = read_json_file(kData / "run/summary.json");
  const auto message = [](const json& j) -> std::string {
    try {
      summary_from_json(j);
    } catch (const std::runtime_error& e) {
      return e.what();
    }
    return "no error";
  };
  json j = good;
  j["observables"]["R"].erase("text");
  EXPECT_NE(message(j).find("observables.R.text"), std::string::npos) << message(j);
  j = good;
  j["seed"] = "one";
  EXPECT_NE(message(j).find("seed"), std::string::npos) << message(j);
  j = good;
  j["fits"]["v"]["default"]["range"] = {1.0};
  EXPECT_NE(message(j).find("fits.v.default.range"), std::string::npos) << message(j);
  j = good;
  j["scene"]["collision"]["r"] = 7.0;
  EXPECT_NE(message(j).find("collision.r"), std::string::npos) << message(j);
  j = good;
  j["schema_version"] = analysis::kSchemaVersion + 1;
  EXPECT_NE(message(j).find("schema_version"), std::string::npos) << message(j);
}

TEST(TheoryJson, KeysOfTheTheoryOutput) {
  const Scene demo = parse_scene_file(std::string(ROUGHGAS_SOURCE_DIR) + "/scenes/demo.toml");
  const json t = theory_json(analysis::theory_for(demo));
  for (const char* k : {"eta", "A", "B", "C", "G", "Gamma"})
    EXPECT_TRUE(t["coefficients"].contains(k));
  EXPECT_TRUE(t["steady_state"]["exists"].get<bool>());
  EXPECT_NEAR(t["steady_state"]["R"].get<double>(), 3.4255, 1e-4);
  EXPECT_TRUE(t["cooling"].contains("tau"));
  EXPECT_FALSE(t.contains("note"));
  EXPECT_EQ(theory_summary_json(analysis::theory_for(demo)), t["steady_state"]);

  // Undriven and r_t = -1: cooling exists without a finite ratio; no steady state.
  Scene cold = demo;
  cold.model.rotational.reset();
  cold.model.r_t = -1;
  const auto th = analysis::theory_for(cold);
  const json c = theory_summary_json(th);
  EXPECT_TRUE(c["exists"].get<bool>());
  EXPECT_FALSE(c.contains("R"));
  EXPECT_TRUE(c.contains("note"));
  EXPECT_FALSE(theory_json(th)["steady_state"]["exists"].get<bool>());
  EXPECT_TRUE(theory_json(th)["steady_state"].contains("reason"));
}

TEST(Reports, RunReportFromTypedSummaryIsUnchanged) {
  const fs::path dir = scratch("run");
  fs::copy_file(kData / "run/summary.json", dir / "summary.json");
  fs::copy_file(kData / "run/histograms.csv", dir / "histograms.csv");
  write_report(dir.string());
  for (const char* f : {"results.tex", "fig3.gp", "fig3_distributions.csv"})
    EXPECT_EQ(read_file(dir / f), read_file(kData / "run" / f)) << f;
  const std::string md = read_file(dir / "report.md"), ref = read_file(kData / "run/report.md");
  // Up to the figures (no snapshot.xyz here, so no Fig. 1), and the exponents line.
  EXPECT_EQ(before(md, "## Figures"), before(ref, "## Figures"));
  const auto line = ref.substr(ref.find("Fitted exponents"));
  EXPECT_NE(md.find(line.substr(0, line.find('\n'))), std::string::npos);
  const json m = read_json_file(dir / "manifest.json");
  EXPECT_EQ(m["version"], "d0a191b");
  EXPECT_EQ(m["seeds"], json::array({1}));
  EXPECT_EQ(m["bootstrap_resamples"], json::array({1999}));
  EXPECT_EQ(m["collisions"], 9929208);
  fs::remove_all(dir);
}

TEST(Reports, SweepReportFromTypedSweepIsUnchanged) {
  const fs::path dir = scratch("sweep");
  const auto sweep = sweep_from_json(read_json_file(kData / "sweep/sweep.json"));
  EXPECT_EQ(sweep_csv(sweep), read_file(kData / "sweep/sweep.csv"));
  write_sweep_outputs(dir.string(), sweep);
  for (const char* f : {"sweep.csv", "sweep.tex", "fig_sweep.csv", "fig_sweep.gp"})
    EXPECT_EQ(read_file(dir / f), read_file(kData / "sweep" / f)) << f;
  const std::string md = read_file(dir / "report.md"), ref = read_file(kData / "sweep/report.md");
  EXPECT_EQ(before(md, "!["), before(ref, "!["));
  // sweep.json is the typed sweep written out: the fixture plus schema_version per point.
  EXPECT_EQ(to_json(sweep_from_json(read_json_file(dir / "sweep.json"))).dump(),
            to_json(sweep).dump());
  fs::remove_all(dir);
}

TEST(Reports, SweepReportSaysWhyAPointsReplicasFailed) {
  const fs::path dir = scratch("sweep-failed");
  auto sweep = sweep_from_json(read_json_file(kData / "sweep/sweep.json"));
  ASSERT_GE(sweep.points.size(), 2u);
  sweep.points[1].summary.replica_failures = {{0, "stopped by the inelastic-collapse guard"},
                                              {2, "stopped by the work limit"}};
  write_sweep_outputs(dir.string(), sweep);
  const std::string md = read_file(dir / "report.md");
  const std::string line = "- " + sweep.points[1].directory + ": 2 of " +
                           std::to_string(sweep.points[1].summary.replicas) +
                           " replicas failed; the first: stopped by the inelastic-collapse guard";
  EXPECT_NE(md.find(line), std::string::npos) << md;
  EXPECT_EQ(md.find("- " + sweep.points[0].directory + ":"), std::string::npos) << md;
  fs::remove_all(dir);
}

TEST(Reports, SweepValuesAreShownInKeyOrder) {
  // A sweep made in memory keeps the --vary order; the files list the keys sorted, as before.
  auto sweep = sweep_from_json(read_json_file(kData / "sweep/sweep.json"));
  for (auto& p : sweep.points) p.values.insert(p.values.begin(), {"run.samples", "200"});
  const std::string csv = sweep_csv(sweep);
  EXPECT_NE(csv.find("\ncollision.r,run.samples,"), std::string::npos) << csv;
  EXPECT_EQ(point_values(sweep.points[0]).begin()->first, "collision.r");
}

// Files written by roughgas before the field tables (tests/reports/data/written: `run` of
// scenes/demo.toml; a sweep over collision.r at 4 replicas; a run with observe.structure and
// run.target): reading and writing again gives the file's bytes, and doing it twice changes
// nothing.
TEST(SummaryJson, WrittenFilesRoundTripToTheirBytes) {
  for (const char* name : {"summary.json", "structure_target.json"}) {
    const std::string bytes = read_file(kData / "written" / name);
    const std::string once = to_json(summary_from_json(json::parse(bytes))).dump(2) + "\n";
    EXPECT_EQ(once, bytes) << name;
    EXPECT_EQ(to_json(summary_from_json(json::parse(once))).dump(2) + "\n", bytes) << name;
  }
  const std::string bytes = read_file(kData / "written/sweep.json");
  const auto sweep = sweep_from_json(json::parse(bytes));
  EXPECT_EQ(sweep.points.size(), 2u);
  EXPECT_EQ(to_json(sweep).dump(2) + "\n", bytes);
  const auto s = summary_from_json(json::parse(read_file(kData / "written/structure_target.json")));
  ASSERT_TRUE(s.structure && s.target);
  EXPECT_FALSE(s.structure->curves.empty());
  EXPECT_EQ(s.target->stopped_by, "every target met");
}

// cost.json of a `roughgas cost` study (tests/reports/data/written/cost.json: 8 replicas of a
// 144-disk scene, --target alpha_v=0.01), written by hand-built JSON before the typed CostStudy.
TEST(SummaryJson, CostStudyRoundTripsToItsBytes) {
  const std::string bytes = read_file(kData / "written/cost.json");
  const auto cost = cost_study_from_json(json::parse(bytes));
  ASSERT_EQ(cost.levels.size(), 5u);
  EXPECT_EQ(cost.levels[0].replicas, 2);
  ASSERT_EQ(cost.scaling.count("alpha_v"), 1u);
  EXPECT_TRUE(cost.scaling.at("alpha_v").target_cpu_s);
  EXPECT_GE(cost.knobs.size(), 5u);
  EXPECT_EQ(to_json(cost).dump(2) + "\n", bytes);
}

// paper.json of `ROUGHGAS_PAPER_PLAN=tiny roughgas paper`, written by hand-built JSON before
// the typed PaperRecord.
TEST(SummaryJson, PaperRecordRoundTripsToItsBytes) {
  const std::string bytes = read_file(kData / "written/paper.json");
  const auto paper = paper_record_from_json(json::parse(bytes));
  EXPECT_EQ(paper.parts.at("fig2"), "fig2");
  ASSERT_EQ(paper.not_simulated.size(), 1u);
  EXPECT_EQ(paper.not_simulated[0].r_t, -1);
  EXPECT_FALSE(paper.targets);
  EXPECT_TRUE(paper.full_run_estimate_s);
  EXPECT_EQ(to_json(paper).dump(2) + "\n", bytes);
}

TEST(SummaryJson, VerdictIsTheEnumAndItsTextOnFile) {
  json j = read_json_file(kData / "written/summary.json");
  EXPECT_EQ(summary_from_json(j).steady_state.verdict, stats::Verdict::reached);
  j["steady_state"]["verdict"] = "inconclusive";
  j["steady_state"]["reached"] = false;
  const auto s = summary_from_json(j);
  EXPECT_EQ(s.steady_state.verdict, stats::Verdict::inconclusive);
  EXPECT_FALSE(s.steady_state.reached());
  EXPECT_EQ(to_json(s)["steady_state"], j["steady_state"]);
  // An equilibrium is a steady state.
  j["steady_state"]["verdict"] = "equilibrium: no drift";
  j["steady_state"]["reached"] = true;
  const auto e = summary_from_json(j);
  EXPECT_EQ(e.steady_state.verdict, stats::Verdict::equilibrium);
  EXPECT_EQ(to_json(e)["steady_state"], j["steady_state"]);
  // Before schema 2 a summary had `reached` only: two outcomes.
  j["steady_state"]["reached"] = false;
  j["steady_state"].erase("verdict");
  EXPECT_EQ(summary_from_json(j).steady_state.verdict, stats::Verdict::not_reached);
  j["steady_state"]["reached"] = true;
  EXPECT_EQ(summary_from_json(j).steady_state.verdict, stats::Verdict::reached);
}

namespace {

std::string read_error(const json& j) {
  try {
    summary_from_json(j);
  } catch (const std::runtime_error& e) {
    return e.what();
  }
  return "no error";
}

// Every value of `j`, as a JSON pointer and its dotted key ("a.b[1]"); of an array only the
// first two elements (the rest are alike).
void leaves(const json& j, const json::json_pointer& at, const std::string& dotted,
            std::vector<std::pair<json::json_pointer, std::string>>& out) {
  out.emplace_back(at, dotted);
  if (j.is_object())
    for (const auto& [k, v] : j.items())
      leaves(v, at / k, dotted.empty() ? k : dotted + "." + k, out);
  if (j.is_array())
    for (std::size_t i = 0; i < std::min<std::size_t>(j.size(), 2); ++i)
      leaves(j[i], at / i, dotted + "[" + std::to_string(i) + "]", out);
}

}  // namespace

TEST(SummaryJson, MalformedValuesGiveOneLineNamingTheKey) {
  const json good = read_json_file(kData / "written/summary.json");
  const auto message = [&](const char* pointer, json value) {
    json j = good;
    j[json::json_pointer(pointer)] = std::move(value);
    return read_error(j);
  };
  // An int beyond int, NaN (written as null) or a float where an integer is expected.
  EXPECT_EQ(message("/replicas", 10000000000000LL),
            "summary: key replicas: expected an integer of at most 10 digits, got 10000000000000");
  EXPECT_EQ(message("/fits/v/default/ndf", nullptr),
            "summary: key fits.v.default.ndf: expected an integer, got null");
  EXPECT_EQ(message("/observables/alpha_omega/resamples", 1999.5),
            "summary: key observables.alpha_omega.resamples: expected an integer, got number");
  EXPECT_EQ(message("/seed", -1), "summary: key seed: expected a non-negative integer, got number");
  EXPECT_EQ(message("/steady_state/verdict", "maybe"),
            "summary: key steady_state.verdict: expected one of \"reached\", \"equilibrium: no "
            "drift\", \"inconclusive\", \"not reached\"");
  EXPECT_EQ(message("/kick_cycle/bins/0/phase", json::array({0.0})),
            "summary: key kick_cycle.bins[0].phase: expected [lo, hi]");
  EXPECT_EQ(message("/observables", json::array()),
            "summary: key observables: expected an object, got array");
  json j = good;
  j["analysis"] = {{"bootstrap_resamples", 1}, {"toys", 0}, {"fit_method", "eyeball"}};
  EXPECT_EQ(read_error(j),
            "summary: key analysis.fit_method: expected \"likelihood\" or \"least-squares\"");
  EXPECT_EQ(read_error(json::array()), "summary: key (top level): expected an object, got array");
  const json sweep = read_json_file(kData / "written/sweep.json");
  j = sweep;
  j["points"][1]["observables"]["R"].erase("text");
  try {
    sweep_from_json(j);
    ADD_FAILURE() << "no error";
  } catch (const std::runtime_error& e) {
    EXPECT_STREQ(e.what(), "sweep: missing key points[1].observables.R.text");
  }
}

// A colleague's folder must never crash the reader: every value of a real summary replaced by
// each kind of wrong value either still reads or gives one line naming that key.
// Each value of `good` replaced by each kind of wrong value; `read` must succeed or throw a
// std::runtime_error of one line starting with `what` and naming that key. Returns the errors.
int corrupt_each_value(const json& good, const std::function<void(const json&)>& read,
                       const std::string& what) {
  std::vector<std::pair<json::json_pointer, std::string>> all;
  leaves(good, json::json_pointer(), "", all);
  const json wrong[] = {nullptr, "x", 1e300, -1, json::array(), json::object(), 4294967296LL};
  int errors = 0;
  for (std::size_t n = 1; n < all.size(); ++n) {
    const auto& [pointer, dotted] = all[n];
    // The scene names its own keys (scene/json.cpp), without the "scene." prefix.
    const bool in_scene = dotted.find("scene.") != std::string::npos;
    const std::string leaf = dotted.substr(dotted.find_last_of('.') + 1);
    for (const json& w : wrong) {
      json j = good;
      j[pointer] = w;
      std::string e;
      try {
        read(j);
        continue;
      } catch (const std::runtime_error& x) {
        e = x.what();
      } catch (const std::exception& x) {
        ADD_FAILURE() << dotted << " = " << w.dump() << ": " << x.what();
        continue;
      }
      ++errors;
      EXPECT_EQ(e.find('\n'), std::string::npos) << e;
      EXPECT_EQ(e.rfind(what + ": ", 0), 0u) << e;
      // An inconsistency between siblings (points and theory) names the sibling.
      const std::string parent = dotted.substr(0, dotted.find_last_of('.'));
      const bool named = in_scene ? e.find(leaf.substr(0, leaf.find('['))) != std::string::npos
                                  : e.find(dotted) != std::string::npos ||
                                        e.find(parent + ".") != std::string::npos;
      EXPECT_TRUE(named) << dotted << " = " << w.dump() << ": " << e;
    }
  }
  return errors;
}

TEST(SummaryJson, EveryCorruptedValueReadsOrNamesItsKey) {
  const auto file = [](const char* name) { return read_json_file(kData / "written" / name); };
  EXPECT_GT(
      corrupt_each_value(
          file("structure_target.json"), [](const json& j) { summary_from_json(j); }, "summary"),
      1000);
  EXPECT_GT(corrupt_each_value(
                file("sweep.json"), [](const json& j) { sweep_from_json(j); }, "sweep"),
            1000);
  EXPECT_GT(corrupt_each_value(
                file("cost.json"), [](const json& j) { cost_study_from_json(j); }, "cost"),
            500);
  EXPECT_GT(corrupt_each_value(
                file("paper.json"), [](const json& j) { paper_record_from_json(j); }, "paper"),
            50);
}

// A referee reads symbols and units, and is told where simulation and mean field disagree:
// the demo's collision rate is far above Enskog's (more than three standard errors), so the
// report says so with the relative difference; where they agree it says nothing.
TEST(Reports, TheRunReportGivesUnitsAndSaysWhereTheoryDisagrees) {
  const fs::path dir = scratch("referee");
  auto s = summary_from_json(read_json_file(kData / "run/summary.json"));
  write_run_report(dir.string(), s, false);
  std::string md = read_file(dir / "report.md");
  EXPECT_NE(md.find("| quantity | value (error) | unit | mean field |"), std::string::npos) << md;
  EXPECT_NE(md.find("| T_tr, translational temperature |"), std::string::npos) << md;
  EXPECT_NE(md.find("| T0 |"), std::string::npos) << md;
  const auto at = md.find("Simulation and mean field differ by more than three standard errors");
  ASSERT_NE(at, std::string::npos) << md;
  EXPECT_NE(md.find("% above the mean field", at), std::string::npos) << md;
  // The measured values set to the mean field's: agreement, no sentence.
  for (const char* k : {"T_tr", "T_rot", "R", "collision_rate"})
    if (const auto t = theory_number(s.theory, k)) s.observables.at(k).value = *t;
  write_run_report(dir.string(), s, false);
  md = read_file(dir / "report.md");
  EXPECT_EQ(md.find("Simulation and mean field differ"), std::string::npos) << md;
  fs::remove_all(dir);
}

// The periodic box has no edge: fig1's script draws the nine images of the box, each clipped to
// the disks that reach into it, so a disk across an edge shows on both sides.
TEST(Reports, TheSnapshotFigureWrapsDisksAcrossThePeriodicEdges) {
  const fs::path dir = scratch("snapshot");
  const std::vector<double> x = {0.5, 50, 99.6}, y = {50, 0.3, 99.9}, w = {1, -1, 0.5};
  write_text_atomic((dir / "snapshot_figure.csv").string(),
                    snapshot_figure_data("# test\n", 100.0, x, y, w));
  snapshot_figure(dir.string(), dir.string(), "fig1", "Fig. 1");
  const std::string gp = read_file(dir / "fig1.gp");
  EXPECT_NE(gp.find("L = 100"), std::string::npos) << gp;
  EXPECT_NE(gp.find("for [i=-1:1] for [j=-1:1]"), std::string::npos) << gp;
  EXPECT_NE(gp.find("(near($1 + i*L)):(near($2 + j*L))"), std::string::npos) << gp;
  fs::remove_all(dir);
}
