// The cost and paper reports rendered from the typed CostStudy and PaperRecord (the fixtures
// in tests/reports/data/written, files roughgas wrote): the rows of report.md come from the
// struct's fields, and `roughgas report DIR` reads the file back into the same report.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "reports/report.hpp"
#include "reports/summary_json.hpp"

namespace fs = std::filesystem;
using nlohmann::json;
using namespace roughgas;
using namespace roughgas::reports;

namespace {

const fs::path kWritten = fs::path(ROUGHGAS_SOURCE_DIR) / "tests/reports/data/written";

std::string read_file(const fs::path& p) {
  std::ifstream f(p, std::ios::binary);
  EXPECT_TRUE(f) << "cannot read " << p;
  std::ostringstream o;
  o << f.rdbuf();
  return o.str();
}

void write_file(const fs::path& p, const std::string& text) {
  std::ofstream(p, std::ios::binary) << text;
}

fs::path scratch(const std::string& name) {
  const fs::path d = fs::temp_directory_path() /
                     ("roughgas-study-" + name + "-" +
                      std::to_string(::testing::UnitTest::GetInstance()->random_seed()));
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

bool has(const std::string& text, const std::string& part) {
  return text.find(part) != std::string::npos;
}

}  // namespace

// cost.json of 8 replicas of a 144-disk scene (--target alpha_v=0.01): each level, scaling and
// knob of the typed study is a row of the report, in the order of the study.
TEST(StudyReports, CostReportHoldsEachLevelScalingAndKnobOfTheStudy) {
  const auto cost = cost_study_from_json(json::parse(read_file(kWritten / "cost.json")));
  const fs::path d = scratch("cost");
  write_cost_report(d.string(), cost);
  const std::string md = read_file(d / "report.md");
  EXPECT_TRUE(has(md, "# roughgas cost report: " + cost.scene.substr(0, 8))) << md.substr(0, 200);
  // Level 0: replicas, sample, CPU and wall seconds as written, then T_rot, R, α_ω, α_v (the
  // exponents with both errors, statistical and fit-range).
  EXPECT_TRUE(
      has(md, "| 0 | 2 | 30.0 | 0.00532 | 0.668 | 66(5) | 3.8(1) | 1.79(9)(2) | 1.53(5)(8) |"))
      << md;
  EXPECT_TRUE(has(md, "| T_rot (T0) | R | α_ω | α_v |")) << md;
  EXPECT_TRUE(has(md,
                  "| alpha_v | 0.0482 | 0.0168 | -0.53(11) | error 0.01: 0.127 CPU s (2.8 × "
                  "the largest budget) |"))
      << md;
  EXPECT_TRUE(has(md,
                  "| N (finite size) | system.N=288 | 0.027 (× 1.9) | -1(1) (-0.81) | "
                  "-0.0(1) (-0.39) | 0.02(5) (0.33) | 0.00(3) (0.16) |"))
      << md;
  EXPECT_TRUE(has(md, cost.advice));
  // What was measured, not "the cost doubles": ×16 sampled collisions, the CPU seconds' ratio.
  EXPECT_FALSE(has(md, "so the cost doubles"));
  EXPECT_TRUE(has(md, "the sampled collisions grew × 16 and the CPU seconds × ")) << md;
  EXPECT_TRUE(fs::exists(d / "cost.tex"));
  EXPECT_TRUE(fs::exists(d / "knobs.tex"));
  const json m = json::parse(read_file(d / "manifest.json"));
  EXPECT_EQ(m.dump().find(cost.analysis) != std::string::npos, true) << m.dump(1);

  // `roughgas report DIR` on the folder: cost.json read back, the same report.
  const fs::path again = scratch("cost-again");
  write_file(again / "cost.json", to_json(cost).dump(2) + "\n");
  write_report(again.string());
  EXPECT_EQ(read_file(again / "report.md"), md);
}

// paper.json of the tiny plan: mode, description, caveats, the wall time and the part
// folders are the record's; r_t = −1 (not simulated) is a row of the Fig. 4 table.
TEST(StudyReports, PaperReportHoldsTheRecordsModePartsAndUnsimulatedPoint) {
  const auto paper = paper_record_from_json(json::parse(read_file(kWritten / "paper.json")));
  const fs::path d = scratch("paper");
  // A sweep (two points over collision.r) stands in for Fig. 4's, so its table is drawn.
  fs::create_directories(d / "fig4");
  write_file(d / "fig4/sweep.json", read_file(kWritten / "sweep.json"));
  write_paper_report(d.string(), paper);
  const std::string md = read_file(d / "report.md");
  EXPECT_TRUE(has(md, "the paper reproduced (tiny (test) mode)")) << md.substr(0, 300);
  EXPECT_TRUE(has(md, paper.description));
  EXPECT_TRUE(has(md, "| -1 | not simulated | ∞ (none) | — | — | no steady state: at r_t = −1"))
      << md;
  EXPECT_TRUE(has(md, "[fig2](fig2/report.md)"));
  EXPECT_TRUE(has(md, "[beyond-r0.1](beyond-r0.1/report.md)"));
  EXPECT_TRUE(has(md, "took 7.3 s of wall time")) << md;
  const json m = json::parse(read_file(d / "manifest.json"));
  EXPECT_TRUE(has(m.dump(), "\"paper_command_wall_s\":7.301994689")) << m.dump(1);
  EXPECT_TRUE(has(m.dump(), "built-in paper plan (tiny (test))"));

  write_file(d / "paper.json", to_json(paper).dump(2) + "\n");
  const fs::path first = d / "report-first.md";
  fs::rename(d / "report.md", first);
  write_report(d.string());
  EXPECT_EQ(read_file(d / "report.md"), read_file(first));
}

// A paper.json without its parts is refused before anything is written, naming the file.
TEST(StudyReports, MalformedStudyFilesAreRefusedNamingTheFile) {
  const fs::path d = scratch("malformed");
  json p = json::parse(read_file(kWritten / "paper.json"));
  p.erase("parts");
  write_file(d / "paper.json", p.dump());
  try {
    write_report(d.string());
    ADD_FAILURE() << "no error";
  } catch (const MalformedResult& e) {
    EXPECT_TRUE(has(e.what(), "paper.json")) << e.what();
    EXPECT_TRUE(has(e.what(), "parts")) << e.what();
  }
  EXPECT_FALSE(fs::exists(d / "report.md"));
  fs::remove(d / "paper.json");
  json c = json::parse(read_file(kWritten / "cost.json"));
  c["levels"][1].erase("cpu_s");
  write_file(d / "cost.json", c.dump());
  try {
    write_report(d.string());
    ADD_FAILURE() << "no error";
  } catch (const MalformedResult& e) {
    EXPECT_TRUE(has(e.what(), "cost.json")) << e.what();
    EXPECT_TRUE(has(e.what(), "cpu_s")) << e.what();
  }
  EXPECT_FALSE(fs::exists(d / "report.md"));
}
