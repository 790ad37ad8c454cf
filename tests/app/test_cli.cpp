#include "app/cli.hpp"
#include "scene/keys.hpp"

#include <cstdio>
#include <initializer_list>
#include <limits>
#include <string>
#include <vector>

#include <gtest/gtest.h>

namespace roughgas::app {
namespace {

CommandLine parse(std::initializer_list<const char*> args) {
  std::vector<const char*> argv{"roughgas"};
  argv.insert(argv.end(), args);
  return parse_command_line(static_cast<int>(argv.size()), argv.data());
}

// The one-line message of the InputError a bad command line throws.
std::string error_of(std::initializer_list<const char*> args) {
  try {
    parse(args);
  } catch (const InputError& e) {
    const std::string what = e.what();
    EXPECT_EQ(what.find('\n'), std::string::npos) << what;
    EXPECT_FALSE(what.empty());
    return what;
  }
  ADD_FAILURE() << "no InputError";
  return "";
}

bool contains(const std::string& s, const std::string& part) {
  return s.find(part) != std::string::npos;
}

TEST(Cli, RunWithEveryOption) {
  const auto cl =
      parse({"run", "scenes/demo.toml", "--replicas", "8", "--threads", "2", "--seed",
             "18446744073709551615", "--out", "out/demo", "--set", "collision.r=0.2",
             "--set=run.samples=10", "--quiet", "--checkpoint-every", "60", "--resume", "out/old"});
  EXPECT_EQ(cl.command, "run");
  EXPECT_TRUE(cl.help_text.empty());
  EXPECT_EQ(cl.scene, "scenes/demo.toml");
  EXPECT_EQ(cl.replicas, 8);
  EXPECT_FALSE(cl.replica_range);
  EXPECT_EQ(cl.threads, 2);
  EXPECT_EQ(cl.seed, std::numeric_limits<std::uint64_t>::max());
  EXPECT_EQ(cl.out, "out/demo");
  EXPECT_EQ(cl.sets, (std::vector<std::string>{"collision.r=0.2", "run.samples=10"}));
  EXPECT_TRUE(cl.quiet);
  EXPECT_EQ(cl.checkpoint_every, 60.0);
  EXPECT_EQ(cl.resume, "out/old");
}

TEST(Cli, RunAndSweepTargetsBecomeTheSceneKey) {
  const auto cl = parse(
      {"run", "a.toml", "--set", "run.seed=2", "--target", "alpha_omega=0.06", "--target", "R=1%"});
  ASSERT_EQ(cl.sets.size(), 2u);
  EXPECT_EQ(cl.sets[0], "run.seed=2");
  EXPECT_EQ(cl.sets[1], "run.target=[\"alpha_omega=0.06\", \"R=1%\"]");
  const auto sw =
      parse({"sweep", "a.toml", "--vary", "collision.r=0.1,0.2", "--target", "T_tr=2%"});
  EXPECT_EQ(sw.sets.back(), "run.target=[\"T_tr=2%\"]");
  EXPECT_TRUE(contains(error_of({"run", "a.toml", "--target", "alpha_omega"}), "--target"));
  EXPECT_TRUE(contains(error_of({"run", "a.toml", "--target", "R=\"1\""}), "--target"));
}

TEST(Cli, RunDefaults) {
  const auto cl = parse({"run", "a.toml"});
  EXPECT_EQ(cl.command, "run");
  EXPECT_FALSE(cl.replicas);
  EXPECT_FALSE(cl.threads);
  EXPECT_FALSE(cl.seed);
  EXPECT_TRUE(cl.out.empty());
  EXPECT_TRUE(cl.sets.empty());
  EXPECT_FALSE(cl.quiet);
  EXPECT_EQ(cl.checkpoint_every, 0.0);
}

TEST(Cli, SetTakesOneValueEach) {
  // The scene after --set is still the positional argument.
  const auto cl = parse({"run", "--set", "a.b=1", "--set", "c.d=2", "scene.toml"});
  EXPECT_EQ(cl.scene, "scene.toml");
  EXPECT_EQ(cl.sets.size(), 2u);
  const auto neg = parse({"run", "s.toml", "--set", "collision.r_t=-1"});
  EXPECT_EQ(neg.sets.at(0), "collision.r_t=-1");
}

TEST(Cli, ReplicaRange) {
  const auto cl = parse({"run", "a.toml", "--replicas", "4:8"});
  EXPECT_FALSE(cl.replicas);
  ASSERT_TRUE(cl.replica_range);
  EXPECT_EQ(cl.replica_range->first, 4);
  EXPECT_EQ(cl.replica_range->second, 8);
  EXPECT_TRUE(contains(error_of({"run", "a.toml", "--replicas", "8:4"}), "0 <= A < B"));
  EXPECT_TRUE(contains(error_of({"run", "a.toml", "--replicas", "4:4"}), "0 <= A < B"));
  EXPECT_TRUE(contains(error_of({"run", "a.toml", "--replicas", "-1:4"}), "0 <= A < B"));
  EXPECT_TRUE(contains(error_of({"run", "a.toml", "--replicas", "1:x"}), "--replicas 1:x"));
  EXPECT_TRUE(contains(error_of({"run", "a.toml", "--replicas", "0"}),
                       "--replicas 0: expected an integer >= 1"));
  EXPECT_TRUE(contains(error_of({"run", "a.toml", "--replicas", "two"}), "--replicas two"));
}

TEST(Cli, BadNumbers) {
  EXPECT_TRUE(contains(error_of({"run", "a.toml", "--threads", "0"}),
                       "--threads 0: expected an integer >= 1"));
  EXPECT_TRUE(contains(error_of({"run", "a.toml", "--threads", "1.5"}), "--threads 1.5"));
  EXPECT_TRUE(contains(error_of({"run", "a.toml", "--seed", "-1"}), "--seed -1: expected"));
  EXPECT_TRUE(contains(error_of({"run", "a.toml", "--seed", "18446744073709551616"}), "--seed"));
  EXPECT_TRUE(
      contains(error_of({"run", "a.toml", "--checkpoint-every", "-5"}), "--checkpoint-every -5"));
  EXPECT_TRUE(contains(error_of({"run", "a.toml", "--set", "collision.r"}),
                       "--set collision.r: expected KEY=VALUE"));
  EXPECT_TRUE(contains(error_of({"run", "a.toml", "--set", "=1"}), "expected KEY=VALUE"));
}

TEST(Cli, BadUsage) {
  EXPECT_TRUE(contains(error_of({"run"}), "SCENE is required"));
  EXPECT_TRUE(contains(error_of({"run", "a.toml", "--frobnicate"}), "--frobnicate"));
  EXPECT_TRUE(contains(error_of({"run", "a.toml", "b.toml"}), "b.toml"));
  EXPECT_TRUE(contains(error_of({"fly"}), "fly"));
  EXPECT_TRUE(contains(error_of({}), "no command given"));
  EXPECT_TRUE(contains(error_of({"run", "a.toml", "--threads"}), "--threads"));
  EXPECT_TRUE(contains(error_of({"theory", "a.toml", "--replicas", "3"}), "--replicas"));
  EXPECT_EQ(error_of({"run", "a.toml", "--bogus"}).rfind("roughgas run: ", 0), 0u);
}

// main() prefixes "roughgas: " once: the message of a bare `roughgas` does not say it again,
// and lists the commands.
TEST(Cli, NoCommandIsSaidOnceWithTheCommands) {
  const auto e = error_of({});
  EXPECT_EQ(e.rfind("no command given", 0), 0u) << e;
  for (const char* c : {"run", "sweep", "theory", "report", "merge", "cost", "paper"})
    EXPECT_TRUE(contains(e, c)) << e;
  EXPECT_EQ(error_of({"fly"}).find("roughgas: "), std::string::npos);
}

// A typo of an option (at most two edits) is answered with the option meant.
TEST(Cli, AnOptionTypoSuggestsTheOption) {
  EXPECT_TRUE(contains(error_of({"run", "a.toml", "--thread", "2"}), "did you mean --threads?"));
  EXPECT_TRUE(contains(error_of({"run", "a.toml", "--replicsa", "2"}), "did you mean --replicas?"));
  EXPECT_TRUE(contains(error_of({"sweep", "a.toml", "--vary", "collision.r=1", "--qiet"}),
                       "did you mean --quiet?"));
  EXPECT_FALSE(contains(error_of({"run", "a.toml", "--frobnicate"}), "did you mean"));
}

TEST(Cli, Sweep) {
  const auto cl = parse({"sweep", "a.toml", "--vary", "collision.r=0.1,0.5,0.9", "--vary",
                         "observe.histograms=[\"v\"],[\"omega\",\"v\"]", "--threads", "3"});
  EXPECT_EQ(cl.command, "sweep");
  ASSERT_EQ(cl.vary.size(), 2u);
  EXPECT_EQ(cl.vary[0].first, "collision.r");
  EXPECT_EQ(cl.vary[0].second, (std::vector<std::string>{"0.1", "0.5", "0.9"}));
  EXPECT_EQ(cl.vary[1].second, (std::vector<std::string>{"[\"v\"]", "[\"omega\",\"v\"]"}));
  EXPECT_EQ(cl.threads, 3);
  EXPECT_TRUE(contains(error_of({"sweep", "a.toml"}), "--vary is required"));
  EXPECT_TRUE(
      contains(error_of({"sweep", "a.toml", "--vary", "collision.r"}), "expected KEY=VALUE"));
  EXPECT_TRUE(
      contains(error_of({"sweep", "a.toml", "--vary", "collision.r=0.1,,0.2"}), "empty value"));
  EXPECT_TRUE(contains(
      error_of({"sweep", "a.toml", "--vary", "collision.r=0.1", "--vary", "collision.r=0.2"}),
      "varied twice"));
}

TEST(Cli, TheoryReportMerge) {
  const auto t = parse({"theory", "a.toml", "--set", "collision.r=0.3"});
  EXPECT_EQ(t.command, "theory");
  EXPECT_EQ(t.scene, "a.toml");
  EXPECT_EQ(t.sets, (std::vector<std::string>{"collision.r=0.3"}));
  const auto r = parse({"report", "out/x"});
  EXPECT_EQ(r.command, "report");
  EXPECT_EQ(r.dir, "out/x");
  EXPECT_TRUE(contains(error_of({"report"}), "DIR is required"));
  const auto m = parse({"merge", "out/all", "out/s0", "out/s1", "out/s2"});
  EXPECT_EQ(m.command, "merge");
  EXPECT_EQ(m.out, "out/all");
  EXPECT_EQ(m.shards, (std::vector<std::string>{"out/s0", "out/s1", "out/s2"}));
  EXPECT_TRUE(contains(error_of({"merge", "out/all"}), "SHARD is required"));
}

TEST(Cli, CostAndPaper) {
  const auto c = parse({"cost", "a.toml", "--target", "alpha_v=0.02", "--target", "R=1e-3", "--out",
                        "o", "--replicas", "4"});
  EXPECT_EQ(c.command, "cost");
  ASSERT_EQ(c.targets.size(), 2u);
  EXPECT_EQ(c.targets[0], (Target{"alpha_v", 0.02, false}));
  EXPECT_EQ(c.targets[1], (Target{"R", 1e-3, false}));
  EXPECT_EQ(c.out, "o");
  EXPECT_EQ(c.replicas, 4);
  EXPECT_TRUE(contains(error_of({"cost", "a.toml", "--target", "R=0"}), "--target R=0"));
  EXPECT_TRUE(contains(error_of({"cost", "a.toml", "--target", "R=abc"}), "--target R=abc"));
  EXPECT_TRUE(contains(error_of({"cost", "a.toml", "--target", "R=100%"}), "--target R=100%"));
}

// cost --target reads KEY=ERROR% as run.target does: a percentage of the value.
TEST(Cli, CostAcceptsPercentTargetsLikeRun) {
  const auto c = parse({"cost", "a.toml", "--target", "R=0.5%", "--target", "T_tr=2%"});
  ASSERT_EQ(c.targets.size(), 2u);
  EXPECT_EQ(c.targets[0], (Target{"R", 0.5, true}));
  EXPECT_EQ(c.targets[1], (Target{"T_tr", 2, true}));
  EXPECT_DOUBLE_EQ(c.targets[0].absolute(3.5), 0.0175);
  Target from_run;
  ASSERT_EQ(parse_target("R=0.5%", from_run), "");
  EXPECT_EQ(c.targets[0], from_run);
  const auto p = parse({"paper", "--out", "paper_out", "--quick", "--threads", "2"});
  EXPECT_EQ(p.command, "paper");
  EXPECT_EQ(p.out, "paper_out");
  EXPECT_TRUE(p.quick);
  EXPECT_EQ(p.threads, 2);
  EXPECT_TRUE(contains(error_of({"paper"}), "--out is required"));
}

TEST(Cli, HelpAndVersionAreSignalled) {
  const auto h = parse({"--help"});
  EXPECT_EQ(h.command, "help");
  EXPECT_TRUE(contains(h.help_text, "run"));
  EXPECT_TRUE(contains(h.help_text, "sweep"));
  const auto rh = parse({"run", "--help"});
  EXPECT_TRUE(contains(rh.help_text, "--replicas")) << rh.help_text;
  EXPECT_TRUE(contains(rh.help_text, "--checkpoint-every"));
  const auto sh = parse({"sweep", "-h"});
  EXPECT_TRUE(contains(sh.help_text, "--vary")) << sh.help_text;
  const auto v = parse({"--version"});
  EXPECT_EQ(v.command, "version");
  EXPECT_EQ(v.help_text, "roughgas " + version_string() + "\n");
}

// The version names the commit that was built, not the one of the last cmake configure (a
// stale hash would mislabel every summary.json and CSV of an incremental build).
TEST(Cli, VersionNamesTheCommitBuilt) {
  std::string head;
  if (FILE* p = popen("git -C '" ROUGHGAS_SOURCE_DIR "' rev-parse --short HEAD 2>/dev/null", "r")) {
    char buf[64] = {};
    if (fgets(buf, sizeof buf, p)) head = buf;
    pclose(p);
  }
  while (!head.empty() && (head.back() == '\n' || head.back() == ' ')) head.pop_back();
  if (head.empty()) GTEST_SKIP() << "not built from a git checkout";
  EXPECT_TRUE(contains(version_string(), head)) << version_string() << " vs HEAD " << head;
  EXPECT_EQ(version_string().rfind(ROUGHGAS_PROJECT_VERSION "+", 0), 0u) << version_string();
}

}  // namespace
}  // namespace roughgas::app
