// roughgas under mpirun: replicas over 1, 2 and 4 ranks give byte-identical summaries to the
// single-process run, a sweep too, and a stopped run leaves shards that complete the result.
#include <gtest/gtest.h>
#include <signal.h>

#include <cstdlib>

#include "tests/e2e/cli_harness.hpp"

namespace roughgas::testing {
namespace {

const std::string kScene = small_scene_text(20);

// What CI needs to start ranks as root in a container, on fewer cores than ranks.
class MpiEnv : public ::testing::Environment {
 public:
  void SetUp() override {
    setenv("OMPI_ALLOW_RUN_AS_ROOT", "1", 1);
    setenv("OMPI_ALLOW_RUN_AS_ROOT_CONFIRM", "1", 1);
    setenv("OMPI_MCA_btl_vader_single_copy_mechanism", "none", 1);
    setenv("OMPI_MCA_rmaps_base_oversubscribe", "1", 1);
  }
};
const auto* const kEnv = ::testing::AddGlobalTestEnvironment(new MpiEnv);

std::string mpirun(int ranks) {
  return std::string(ROUGHGAS_MPIEXEC) + " --oversubscribe -np " + std::to_string(ranks) + " " +
         ROUGHGAS_EXE;
}

// summary.json minus its timing, as text: byte for byte, not only equal as JSON values.
std::string summary_text(const std::string& dir) {
  return summary_without_timing(dir).dump(1);
}

TEST(MpiCli, OneTwoFourRanksGiveTheSingleProcessBits) {
  ScratchDir d("mpi-ranks");
  const auto scene = scene_file(d, kScene);
  const auto ref = run_cli("run " + scene + " --quiet --threads 2 --out " + d / "ref");
  ASSERT_EQ(ref.code, 0) << ref.output;
  for (const int ranks : {1, 2, 4}) {
    const std::string out = d / ("np" + std::to_string(ranks));
    // Fewer threads per rank with more ranks, so both kinds of workers take replicas.
    const std::string threads = ranks == 4 ? "1" : "2";
    const auto r = run_shell(mpirun(ranks) + " run " + scene + " --quiet --threads " + threads +
                             " --out " + out);
    ASSERT_EQ(r.code, 0) << ranks << " ranks:\n" << r.output;
    EXPECT_EQ(summary_text(d / "ref"), summary_text(out)) << ranks << " ranks";
    for (const char* f : {"histograms.csv", "timeseries.csv"})
      EXPECT_EQ(read_text(d / "ref/" + std::string(f)), read_text(out + "/" + f))
          << ranks << " ranks, " << f;
    EXPECT_FALSE(std::filesystem::exists(out + "/partial"));
  }
}

TEST(MpiCli, SweepOverTwoRanksGivesTheSingleProcessBits) {
  ScratchDir d("mpi-sweep");
  const auto scene = scene_file(d, kScene);
  const std::string vary = " --vary collision.r=0.5,0.7 --quiet --threads 1 --out ";
  const auto ref = run_cli("sweep " + scene + vary + d / "ref");
  ASSERT_EQ(ref.code, 0) << ref.output;
  const auto r = run_shell(mpirun(2) + " sweep " + scene + vary + d / "np2");
  ASSERT_EQ(r.code, 0) << r.output;
  auto a = nlohmann::json::parse(read_text(d / "ref/sweep.json"));
  auto b = nlohmann::json::parse(read_text(d / "np2/sweep.json"));
  ASSERT_EQ(a["points"].size(), 2u);
  ASSERT_EQ(b["points"].size(), 2u);
  for (auto* j : {&a, &b}) {
    for (auto& p : (*j)["points"]) p.erase("cost");
  }
  EXPECT_EQ(a.dump(1), b.dump(1));
  for (const char* p : {"r=0.5", "r=0.7"})
    EXPECT_EQ(summary_text(d / "ref/" + std::string(p)), summary_text(d / "np2/" + std::string(p)))
        << p;
}

TEST(MpiCli, StoppedRunLeavesShardsThatCompleteTheResult) {
  ScratchDir d("mpi-stop");
  // Replicas long enough that the signal lands while some are done and others are not: Open
  // MPI's mpirun passes a SIGTERM on to the ranks only after odls_base_sigkill_timeout (1 s),
  // so the ranks must still have well over a second of work when the first shard appears.
  std::string text = kScene;
  text.replace(text.find("replicas = 6"), 12, "replicas = 8");
  text.replace(text.find("sample = 200"), 12, "sample = 24000");
  const auto scene = scene_file(d, text);
  ASSERT_EQ(run_cli("run " + scene + " --quiet --threads 2 --out " + d / "ref").code, 0);

  const std::string out = d / "cut";
  const pid_t pid = fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    const std::string cmd = "exec " + mpirun(2) + " run " + scene +
                            " --quiet --threads 1 --checkpoint-every 0.2 --out " + out + " >" +
                            d / "cut.log" + " 2>&1";
    execl("/bin/sh", "sh", "-c", cmd.c_str(), static_cast<char*>(nullptr));
    _exit(127);
  }
  // Wait until rank 0 has some replicas back (it saves them every 0.2 s), then stop the job
  // the way a batch system does: SIGTERM to mpirun, which forwards it to every rank.
  bool some_done = false;
  for (int i = 0; i < 600 && !some_done; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
    some_done = std::filesystem::exists(out + "/partial/MISSING.txt");
  }
  kill(pid, SIGTERM);
  int st = 0;
  waitpid(pid, &st, 0);
  const std::string log = read_text(d / "cut.log");
  // Caught only after the last replica (the ranks were faster than the signal), the run keeps
  // replicas.bin for `roughgas report`, which other tests cover, and leaves no shards.
  const bool after_simulation =
      !std::filesystem::exists(out + "/partial") && std::filesystem::exists(out + "/replicas.bin");
  if (!some_done || after_simulation || std::filesystem::exists(out + "/summary.json"))
    GTEST_SKIP() << "the run was not caught mid-way; log:\n" << log;
  ASSERT_TRUE(WIFEXITED(st)) << log;
  EXPECT_NE(WEXITSTATUS(st), 0) << log;
  const std::string note = read_text(out + "/partial/MISSING.txt");
  ASSERT_NE(note.find("roughgas merge"), std::string::npos) << note;

  // Run the missing replicas exactly as the note says (without mpirun), then merge.
  std::istringstream lines(note);
  for (std::string line; std::getline(lines, line);) {
    const auto at = line.find("roughgas run ");
    if (at == std::string::npos) continue;
    const auto r = run_cli(line.substr(at + 9) + " --quiet --threads 2");
    ASSERT_EQ(r.code, 0) << line << "\n" << r.output;
  }
  std::string shards;
  for (const auto& e : std::filesystem::directory_iterator(out + "/partial"))
    if (e.is_directory()) shards += " " + e.path().string();
  const auto m = run_cli("merge " + out + shards);
  ASSERT_EQ(m.code, 0) << m.output;
  EXPECT_EQ(summary_text(d / "ref"), summary_text(out));
}

}  // namespace
}  // namespace roughgas::testing
