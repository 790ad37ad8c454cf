// Bad input, row by row against the real executable: every row must exit 2 with
// exactly one line on stderr naming the key/option/file and what is allowed, nothing on stdout,
// and leave no output behind (no new file anywhere in the scratch folder, no --out folder).
// The same rows make docs/bad-input.md (the README's table): BadInputTable.DocIsCurrent checks
// that the file is what the executable prints today; regenerate it with
//   ROUGHGAS_WRITE_BAD_INPUT_DOC=1 build/tests/e2e/hard/roughgas_bad_input_tests
//       --gtest_filter=BadInputTable.DocIsCurrent   (one command line)
#include <gtest/gtest.h>
#include <signal.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <set>
#include <string>
#include <vector>

#include "tests/e2e/cli_harness.hpp"
#include "tests/e2e/hard/run_exe.hpp"

namespace roughgas::testing {
namespace {

namespace fs = std::filesystem;

// A small valid scene; rows break one thing in it. Line numbers matter to some messages.
const std::string kBase =
    "[system]\n"              // 1
    "N = 64\n"                // 2
    "area_fraction = 0.34\n"  // 3
    "[collision]\n"           // 4
    "r = 0.5\n"               // 5
    "r_t = 1.0\n"             // 6
    "[driving.rotational]\n"  // 7
    "f_dr = 20.0\n"           // 8
    "T_dr = 1.0\n"            // 9
    "[run]\n"                 // 10
    "replicas = 2\n"          // 11
    "equilibrate = 5\n"       // 12
    "sample = 10\n"           // 13
    "samples = 8\n"           // 14
    "[observe]\n"             // 15
    "bootstrap = 0\n";        // 16

std::string edited(const std::string& from, const std::string& to) {
  std::string s = kBase;
  const auto p = s.find(from);
  if (p == std::string::npos) return "# edit failed: " + from + "\n";
  return s.replace(p, from.size(), to);
}

enum class Setup {
  none,
  corrupt_checkpoint,
  empty_dir,
  regular_file,
  garbage_shard,
  foreign,
  used_folder,
  scene_in_folder,
  corrupt_summary,
  overlapping_shards
};

struct Row {
  std::string id;    // test name
  std::string what;  // "refused" column of the table
  std::vector<std::string> args;
  std::vector<std::string> expect;  // substrings of the stderr line
  std::string scene = kBase;        // written to scene.toml in the scratch folder (the cwd)
  Setup setup = Setup::none;
  std::string scene_note;  // shown in the table when the scene file itself is the bad input
};

std::vector<std::string> run_set(const std::string& kv) {
  return {"run", "scene.toml", "--quiet", "--out", "out", "--set", kv};
}
std::vector<std::string> run_with(std::vector<std::string> extra) {
  std::vector<std::string> a = {"run", "scene.toml", "--quiet", "--out", "out"};
  a.insert(a.end(), extra.begin(), extra.end());
  return a;
}

// The long scene the foreign-checkpoint row interrupts.
const std::string kLong = edited("sample = 10", "sample = 1000000");

// Rows leave the trailing members at their defaults.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmissing-field-initializers"
const std::vector<Row>& rows() {
  static const std::vector<Row> r = {
      // ---- collision rule
      {"RAbove1", "`collision.r` > 1", run_set("collision.r=1.5"), {"collision.r", "0 <= r <= 1"}},
      {"RNegative",
       "`collision.r` < 0",
       run_set("collision.r=-0.1"),
       {"collision.r", "0 <= r <= 1"}},
      {"RNotANumber",
       "`collision.r` NaN",
       run_set("collision.r=nan"),
       {"collision.r", "0 <= r <= 1"}},
      {"RString",
       "`collision.r` of the wrong type (string)",
       run_set("collision.r=\"x\""),
       {"collision.r", "wrong type", "0 <= r <= 1", "string"}},
      {"RStringInFile",
       "`collision.r` of the wrong type in the scene file",
       run_with({}),
       {"collision.r", "wrong type", "0 <= r <= 1", "scene.toml:5"},
       edited("r = 0.5", "r = \"x\""),
       Setup::none,
       "`r = \"x\"`"},
      {"RtAbove1",
       "`collision.r_t` > 1",
       run_set("collision.r_t=1.5"),
       {"collision.r_t", "-1 <= r_t <= 1"}},
      {"RtBelowMinus1",
       "`collision.r_t` < −1",
       run_set("collision.r_t=-1.1"),
       {"collision.r_t", "-1 <= r_t <= 1"}},
      {"TcNegative", "`collision.tc` < 0", run_set("collision.tc=-1"), {"collision.tc", "0 <= tc <= 1e+12"}},
      // ---- system
      {"QZero", "`system.q` = 0", run_set("system.q=0"), {"system.q", "q <= 1"}},
      {"QNegative", "`system.q` < 0", run_set("system.q=-0.4"), {"system.q", "q <= 1"}},
      {"NOne", "`system.N` < 2", run_set("system.N=1"), {"system.N", "N >= 2"}},
      {"NFraction",
       "`system.N` not an integer",
       run_set("system.N=1.5"),
       {"system.N", "wrong type", "integer N >= 2"}},
      {"NumberOfDisksTooLarge",
       "`system.N` beyond int",
       run_set("system.N=1e20"),
       {"system.N", "2 <= N <= 2147483647"}},
      {"NuZero",
       "`system.area_fraction` = 0",
       run_set("system.area_fraction=0"),
       {"system.area_fraction", "area_fraction <= 0.85"}},
      {"NuNegative",
       "`system.area_fraction` < 0",
       run_set("system.area_fraction=-0.1"),
       {"system.area_fraction", "area_fraction <= 0.85"}},
      {"NuUnpreparable",
       "`system.area_fraction` above the lattice start's 0.85",
       run_set("system.area_fraction=0.88"),
       {"system.area_fraction", "cannot be prepared", "area_fraction <= 0.85"}},
      {"NuAtClosePacking",
       "`system.area_fraction` at close packing",
       run_set("system.area_fraction=0.9069"),
       {"system.area_fraction", "close packing", "area_fraction <= 0.85"}},
      {"NuAboveClosePacking",
       "`system.area_fraction` above close packing",
       run_set("system.area_fraction=0.95"),
       {"system.area_fraction", "close packing", "area_fraction <= 0.85"}},
      // ---- driving
      {"FdrZero",
       "`driving.rotational.f_dr` = 0",
       run_set("driving.rotational.f_dr=0"),
       {"driving.rotational.f_dr", "1e-12 <= f_dr <= 1e+12"}},
      {"FdrNegative",
       "`driving.rotational.f_dr` < 0",
       run_set("driving.rotational.f_dr=-1"),
       {"driving.rotational.f_dr", "1e-12 <= f_dr <= 1e+12"}},
      {"TdrZero",
       "`driving.rotational.T_dr` = 0",
       run_set("driving.rotational.T_dr=0"),
       {"driving.rotational.T_dr", "1e-12 <= T_dr <= 1e+12"}},
      // ---- run and observe
      {"EquilibrateNegative",
       "negative span `run.equilibrate`",
       run_set("run.equilibrate=-1"),
       {"run.equilibrate", "0 <= equilibrate <= 1e+09"}},
      {"SampleNegative",
       "negative span `run.sample`",
       run_set("run.sample=-5"),
       {"run.sample", "0 < sample <= 1e+09"}},
      {"SamplesOne",
       "`run.samples` < 4",
       run_set("run.samples=1"),
       {"run.samples", "samples >= 4"}},
      {"ReplicasKeyZero",
       "`run.replicas` < 1",
       run_set("run.replicas=0"),
       {"run.replicas", "replicas >= 1"}},
      {"BinsOne",
       "`observe.bins` < 2",
       run_set("observe.bins=1"),
       {"observe.bins", "2 <= bins <= 100000"}},
      {"RangeNegative",
       "`observe.range` ≤ 0",
       run_set("observe.range=-1"),
       {"observe.range", "0 < range <= 1e+06"}},
      {"UnknownHistogram",
       "unknown histogram name",
       run_set("observe.histograms=[\"x\"]"),
       {"observe.histograms", "\"omega\", \"v\""}},
      // ---- keys and files
      {"UnknownKeySet",
       "unknown key in `--set` (nearest key suggested)",
       run_set("collision.rt=0.5"),
       {"collision.rt", "did you mean collision.r_t?"}},
      {"UnknownKeySetFarOff",
       "unknown key in `--set`, nothing close",
       run_set("foo.bar=1"),
       {"unknown key foo.bar"}},
      {"UnknownKeyInFile",
       "unknown key in the scene file (nearest key suggested)",
       run_with({}),
       {"unknown key collision.rt", "did you mean collision.r_t?", "scene.toml:6"},
       edited("r_t = 1.0", "rt = 1.0"),
       Setup::none,
       "`rt = 1.0` in `[collision]`"},
      {"UnknownTable",
       "unknown table (nearest table suggested)",
       run_with({}),
       {"unknown table [sytem]", "did you mean [system]?"},
       edited("[system]", "[sytem]"),
       Setup::none,
       "`[sytem]`"},
      {"MissingRequiredKey",
       "a required key missing",
       run_with({}),
       {"missing required key collision.r", "0 <= r <= 1"},
       edited("r = 0.5\n", ""),
       Setup::none,
       "no `r` in `[collision]`"},
      {"RequiredTableRemoved",
       "a required table removed",
       run_set("system=false"),
       {"[system]", "required"}},
      {"TomlSyntaxError",
       "TOML syntax error",
       run_with({}),
       {"scene.toml:5", "TOML syntax error"},
       edited("r = 0.5", "r = = 0.5"),
       Setup::none,
       "`r = = 0.5`"},
      {"MissingSceneFile",
       "a missing scene file",
       {"run", "missing.toml", "--quiet", "--out", "out"},
       {"missing.toml", "No such file"}},
      {"SceneIsADirectory",
       "a directory as the scene file",
       {"run", ".", "--quiet", "--out", "out"},
       {"cannot read scene file", "directory"}},
      {"OutUnwritable",
       "an output directory that cannot be created",
       {"run", "scene.toml", "--quiet", "--out", "/proc/roughgas-x"},
       {"/proc/roughgas-x", "output directory"}},
      {"OutUnderARegularFile",
       "an output directory under a regular file",
       {"run", "scene.toml", "--quiet", "--out", "file/out"},
       {"file/out", "output directory", "Not a directory"},
       kBase,
       Setup::regular_file},
      // ---- options
      {"ThreadsZero", "`--threads 0`", run_with({"--threads", "0"}), {"--threads 0", ">= 1"}},
      {"ThreadsWord",
       "`--threads` not a number",
       run_with({"--threads", "x"}),
       {"--threads x", ">= 1"}},
      {"ReplicasOptionZero",
       "`--replicas 0`",
       run_with({"--replicas", "0"}),
       {"--replicas 0", ">= 1"}},
      {"ReplicaRangeReversed",
       "`--replicas A:B` with A ≥ B",
       run_with({"--replicas", "5:3"}),
       {"--replicas 5:3", "0 <= A < B"}},
      {"ReplicaRangeOutside",
       "`--replicas A:B` beyond `run.replicas`",
       run_with({"--replicas", "1:9"}),
       {"--replicas 1:9", "0:2"}},
      {"SeedNegative",
       "`--seed` < 0",
       run_with({"--seed", "-1"}),
       {"--seed -1", "0 <= S <= 18446744073709551615"}},
      {"CheckpointEveryNegative",
       "`--checkpoint-every` < 0",
       run_with({"--checkpoint-every", "-1"}),
       {"--checkpoint-every -1", ">= 0"}},
      {"SetWithoutValue",
       "`--set` without `=`",
       run_with({"--set", "collision.r"}),
       {"--set collision.r", "KEY=VALUE"}},
      {"UnknownOption", "an unknown option", run_with({"--thread", "2"}), {"--thread"}},
      {"UnknownCommand", "an unknown command", {"frobnicate"}, {"frobnicate", "--help"}},
      // ---- checkpoints, shards, other commands
      {"CorruptCheckpoint",
       "a corrupt checkpoint",
       run_with({"--resume", "ck"}),
       {"ck/checkpoint.bin", "not a roughgas file"},
       kBase,
       Setup::corrupt_checkpoint},
      {"ResumeWithoutCheckpoint",
       "`--resume` of a folder without a checkpoint",
       run_with({"--resume", "empty"}),
       {"--resume empty", "no checkpoint.bin"},
       kBase,
       Setup::empty_dir},
      {"ForeignCheckpoint",
       "a checkpoint of another scene or seed",
       {"run", "scene.toml", "--quiet", "--seed", "2", "--resume", "cut"},
       {"cut/checkpoint.bin", "another scene or seed"},
       kLong,
       Setup::foreign},
      {"MergeNonShard",
       "`merge` of a folder that is not a shard",
       {"merge", "out", "empty"},
       {"shard empty", "replicas.bin"},
       kBase,
       Setup::empty_dir},
      {"MergeGarbageShard",
       "`merge` of a corrupt shard",
       {"merge", "out", "junk"},
       {"shard junk", "not a roughgas file"},
       kBase,
       Setup::garbage_shard},
      {"SweepBadValue",
       "`sweep` with one bad value (all points checked before any runs)",
       {"sweep", "scene.toml", "--quiet", "--out", "out", "--vary", "collision.r=0.1,1.3"},
       {"collision.r = 1.3", "0 <= r <= 1"}},
      {"TheoryBadValue",
       "`theory` with a bad value",
       {"theory", "scene.toml", "--set", "collision.r=1.5"},
       {"collision.r", "0 <= r <= 1"}},
      {"TheoryVaryBadValue",
       "`theory --vary` with one bad value (all points checked before anything is written)",
       {"theory", "scene.toml", "--quiet", "--out", "out", "--vary", "collision.r_t=0,-1.5"},
       {"collision.r_t = -1.5", "-1 <= r_t <= 1"}},
      {"TheoryOutWithoutVary",
       "`theory --out` without `--vary`",
       {"theory", "scene.toml", "--out", "out"},
       {"--out out", "--vary"}},
      {"ReportFitRangeReversed",
       "`report --fit-range` with A >= B",
       {"report", "empty", "--fit-range", "4:-4"},
       {"--fit-range 4:-4", "A < B"},
       kBase,
       Setup::empty_dir},
      {"ReportFitMethodUnknown",
       "`report --fit-method` that is not a method",
       {"report", "empty", "--fit-method", "median"},
       {"--fit-method median", "likelihood or least-squares"},
       kBase,
       Setup::empty_dir},
      {"ReportRefitWithoutReplicas",
       "`report --fit-range` of a folder without `replicas.bin`",
       {"report", "empty", "--fit-range", "-4:4"},
       {"report empty", "replicas.bin"},
       kBase,
       Setup::empty_dir},
      {"ReportNothingThere",
       "`report` of a folder without results",
       {"report", "empty"},
       {"report empty", "summary.json"},
       kBase,
       Setup::empty_dir},
      {"ReportCorruptSummary",
       "`report` of a corrupt `summary.json`",
       {"report", "bad"},
       {"report bad", "bad/summary.json", "not valid JSON"},
       kBase,
       Setup::corrupt_summary},
      {"MergeOverlappingShards",
       "`merge` of overlapping shards",
       {"merge", "out", "a", "b"},
       {"overlap", "a has replicas 0:2", "b has replicas 1:2"},
       kBase,
       Setup::overlapping_shards},
      // ---- output folders
      {"OutHoldsAnotherRun",
       "an output folder that holds another run (no `--replace`)",
       {"run", "scene.toml", "--quiet", "--out", "used"},
       {"used", "holds another run", "--replace"},
       kBase,
       Setup::used_folder},
      {"OutHoldsTheInput",
       "an output folder that holds the input scene as `scene.toml`",
       {"run", "used/scene.toml", "--quiet", "--out", "used"},
       {"used", "holds the input"},
       kBase,
       Setup::scene_in_folder},
  };
  return r;
}
#pragma GCC diagnostic pop

std::set<std::string> files_under(const std::string& dir) {
  std::set<std::string> s;
  for (const auto& e : fs::recursive_directory_iterator(dir)) s.insert(e.path().string());
  return s;
}

// Interrupts a long run of scene.toml with SIGINT so `cut/checkpoint.bin` is a real checkpoint.
void make_checkpoint(const ScratchDir& d) {
  const pid_t pid = fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    if (chdir(d.str().c_str()) != 0) _exit(126);
    const int nul = open("/dev/null", O_WRONLY);
    if (nul >= 0) dup2(nul, 2);
    execl(ROUGHGAS_EXE, ROUGHGAS_EXE, "run", "scene.toml", "--quiet", "--threads", "2", "--out",
          "cut", static_cast<char*>(nullptr));
    _exit(127);
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(500));
  kill(pid, SIGINT);
  int st = 0;
  waitpid(pid, &st, 0);
  ASSERT_TRUE(WIFEXITED(st));
  ASSERT_EQ(WEXITSTATUS(st), 4) << "the run should have been interrupted with a checkpoint";
  ASSERT_TRUE(fs::exists(d / "cut/checkpoint.bin"));
}

void prepare(const ScratchDir& d, const Row& row) {
  write_text(d / "scene.toml", row.scene);
  switch (row.setup) {
    case Setup::none:
      break;
    case Setup::corrupt_checkpoint:
      fs::create_directories(d / "ck");
      write_text(d / "ck/checkpoint.bin", "definitely not a checkpoint");
      break;
    case Setup::empty_dir:
      fs::create_directories(d / "empty");
      break;
    case Setup::regular_file:
      write_text(d / "file", "a regular file\n");
      break;
    case Setup::garbage_shard:
      fs::create_directories(d / "junk");
      write_text(d / "junk/replicas.bin", "garbage");
      write_text(d / "junk/summary.json", "{}");
      break;
    case Setup::foreign:
      make_checkpoint(d);
      break;
    case Setup::used_folder:
      fs::create_directories(d / "used");
      write_text(d / "used/summary.json", "{}\n");
      break;
    case Setup::scene_in_folder:
      fs::create_directories(d / "used");
      write_text(d / "used/scene.toml", row.scene);
      break;
    case Setup::corrupt_summary:
      fs::create_directories(d / "bad");
      write_text(d / "bad/summary.json", "{\"schema_version\": 2,");
      break;
    case Setup::overlapping_shards: {
      ExeOptions o;
      o.cwd = d.str();
      o.timeout_s = 60;
      ASSERT_EQ(
          run_exe({"run", "scene.toml", "--quiet", "--replicas", "0:2", "--out", "a"}, o).code, 0);
      ASSERT_EQ(
          run_exe({"run", "scene.toml", "--quiet", "--replicas", "1:2", "--out", "b"}, o).code, 0);
      break;
    }
  }
}

struct Outcome {
  ExeResult exe;
  std::set<std::string> before, after;
  bool out_has_files = false;
};

Outcome run_row(const Row& row) {
  ScratchDir d("bad-" + row.id);
  Outcome o;
  prepare(d, row);
  o.before = files_under(d.str());
  ExeOptions opt;
  opt.cwd = d.str();
  opt.timeout_s = 60;
  o.exe = run_exe(row.args, opt);
  o.after = files_under(d.str());
  if (fs::exists(d / "out")) o.out_has_files = !fs::is_empty(d / "out");
  // An empty --out folder is tolerated by the contract ("no output files") but still listed:
  o.after.erase(d / "out");
  return o;
}

std::string command_text(const Row& row) {
  std::string s = "roughgas";
  for (const auto& a : row.args) {
    const bool quote = a.find_first_of(" \"[]") != std::string::npos;
    s += " " + (quote ? "'" + a + "'" : a);
  }
  return s;
}

class BadInput : public ::testing::TestWithParam<Row> {};

TEST_P(BadInput, ExitsTwoWithOneLineAndNoOutput) {
  const Row& row = GetParam();
  const Outcome o = run_row(row);
  if (HasFatalFailure()) return;
  SCOPED_TRACE(command_text(row));
  ASSERT_FALSE(o.exe.timed_out);
  EXPECT_EQ(o.exe.code, 2) << "stderr: " << o.exe.err << "\nstdout: " << o.exe.out;
  EXPECT_TRUE(o.exe.out.empty()) << "stdout: " << o.exe.out;
  // Exactly one line, ending in a newline.
  EXPECT_EQ(std::count(o.exe.err.begin(), o.exe.err.end(), '\n'), 1) << o.exe.err;
  ASSERT_FALSE(o.exe.err.empty());
  EXPECT_EQ(o.exe.err.back(), '\n');
  EXPECT_EQ(o.exe.err.rfind("roughgas: ", 0), 0u) << o.exe.err;
  for (const auto& e : row.expect)
    EXPECT_NE(o.exe.err.find(e), std::string::npos) << "expected '" << e << "' in: " << o.exe.err;
  // No partial output: nothing new in the scratch folder, nothing removed, no files in out/.
  EXPECT_FALSE(o.out_has_files);
  std::vector<std::string> added, removed;
  std::set_difference(o.after.begin(), o.after.end(), o.before.begin(), o.before.end(),
                      std::back_inserter(added));
  std::set_difference(o.before.begin(), o.before.end(), o.after.begin(), o.after.end(),
                      std::back_inserter(removed));
  for (const auto& a : added) ADD_FAILURE() << "left behind: " << a;
  for (const auto& r : removed) ADD_FAILURE() << "removed: " << r;
}

INSTANTIATE_TEST_SUITE_P(Rows, BadInput, ::testing::ValuesIn(rows()),
                         [](const ::testing::TestParamInfo<Row>& i) { return i.param.id; });

// ---------------------------------------------------------------------------------------
// docs/bad-input.md: the same rows with what the executable prints.

std::string md_cell(std::string s) {
  std::string out;
  for (char c : s) {
    if (c == '|')
      out += "\\|";
    else if (c != '\n')
      out += c;
  }
  return out;
}

std::string render_table() {
  std::string md =
      "<!-- Generated by tests/e2e/test_bad_input.cpp (BadInputTable.DocIsCurrent) from what\n"
      "     build/roughgas prints; do not edit by hand. Regenerate:\n"
      "     ROUGHGAS_WRITE_BAD_INPUT_DOC=1 build/tests/e2e/hard/roughgas_bad_input_tests "
      "--gtest_filter=BadInputTable.DocIsCurrent -->\n"
      "## Bad input\n\n"
      "Every row is refused before anything runs: exit code 2, exactly this one line on stderr,\n"
      "nothing on stdout and no output files. `scene.toml` is a valid scene except where the\n"
      "row says what its file contains. Failures *inside* a run (a replica stopped by the\n"
      "inelastic-collapse guard, a fit that does not converge) are not bad input: they are\n"
      "listed per replica in `summary.json` → `replica_failures`, the other replicas finish,\n"
      "and the exit code is 3. A result folder given to `report` or `merge` is untrusted\n"
      "input too: [untrusted-input.md](untrusted-input.md) states what is checked there.\n\n"
      "| refused | example | stderr (exit 2) |\n"
      "|---|---|---|\n";
  for (const auto& row : rows()) {
    const Outcome o = run_row(row);
    std::string what = row.what;
    if (!row.scene_note.empty()) what += ": " + row.scene_note;
    std::string err = o.exe.err;
    while (!err.empty() && err.back() == '\n') err.pop_back();
    md += "| " + md_cell(what) + " | `" + md_cell(command_text(row)) + "` | `" + md_cell(err) +
          "` |\n";
  }
  return md;
}

TEST(BadInputTable, DocIsCurrent) {
  const std::string path = std::string(ROUGHGAS_SOURCE_DIR) + "/docs/bad-input.md";
  const std::string md = render_table();
  if (const char* w = std::getenv("ROUGHGAS_WRITE_BAD_INPUT_DOC"); w && std::string(w) == "1") {
    fs::create_directories(fs::path(path).parent_path());
    write_text(path, md);
  }
  EXPECT_EQ(read_text(path), md) << "docs/bad-input.md is out of date; regenerate it with "
                                    "ROUGHGAS_WRITE_BAD_INPUT_DOC=1 (see the top of this file)";
}

}  // namespace
}  // namespace roughgas::testing
