// A result folder is untrusted input: someone downloads a colleague's folder and runs
// `roughgas report DIR` or `roughgas merge` on it (docs/bad-input.md). Each test plants what
// such a folder could hold and fails on the executable before the fix
// (ROUGHGAS_EXE_OVERRIDE=/work/base/build/roughgas).
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/stat.h>

#include <algorithm>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "tests/faults/fault_harness.hpp"

namespace roughgas::testing {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

ExeResult run_in(const ScratchDir& d, const std::vector<std::string>& args, bool figures = false,
                 double timeout_s = 60, long long file_size_limit = -1) {
  ExeOptions o;
  o.cwd = d.str();
  o.timeout_s = timeout_s;
  o.figures = figures;
  o.file_size_limit = file_size_limit;
  return run_exe(args, o);
}

// A finished run of kTiny in DIR/NAME (figures drawn when gnuplot is on PATH).
void make_run(const ScratchDir& d, const std::string& name, bool figures,
              const std::string& extra = "") {
  write_text(d / "scene.toml", kTiny + extra);
  const auto r = run_in(d, {"run", "scene.toml", "--quiet", "--out", name}, figures);
  ASSERT_EQ(r.code, 0) << describe(r);
}

void edit_json(const std::string& path, const std::function<void(json&)>& f) {
  json j = json::parse(read_text(path));
  f(j);
  write_text(path, j.dump(2));
}

// ---- the saved replicas: frame (magic, version, payload, CRC-32) patched in place ----------
std::uint32_t crc32(const std::string& b, std::size_t at, std::size_t n) {
  std::uint32_t c = 0xffffffffu;
  for (std::size_t i = at; i < at + n; ++i) {
    c ^= static_cast<unsigned char>(b[i]);
    for (int k = 0; k < 8; ++k) c = (c >> 1) ^ (0xedb88320u & (0u - (c & 1u)));
  }
  return ~c;
}
template <class T>
T get(const std::string& b, std::size_t at) {
  T v;
  std::memcpy(&v, b.data() + at, sizeof v);
  return v;
}
template <class T>
void put(std::string& b, std::size_t at, T v) {
  std::memcpy(b.data() + at, &v, sizeof v);
}
// Offsets in replicas.bin: the payload, the header's first/last, the first replica's index.
struct Layout {
  std::size_t payload, len, first, last, index0;
};
Layout layout(const std::string& b) {
  Layout l{};
  const auto magic = get<std::uint64_t>(b, 0);
  l.payload = 8 + magic + 4 + 8;
  l.len = get<std::uint64_t>(b, 8 + magic + 4);
  const auto fp = get<std::uint64_t>(b, l.payload);
  l.first = l.payload + 8 + fp;
  l.last = l.first + 4;
  l.index0 = l.last + 4 + 4;
  return l;
}
void reseal(std::string& b) {
  const Layout l = layout(b);
  put<std::uint32_t>(b, l.payload + l.len, crc32(b, l.payload, l.len));
}

// ---- gnuplot ---------------------------------------------------------------------------------
// gnuplot ends a command at a newline even inside an open string: a text of summary.json with
// newlines ran system() when the report drew fig3.
TEST(Untrusted, ReportNeverRunsAFoldersTextInGnuplot) {
  ScratchDir d("u-gp");
  make_run(d, "out", false);
  edit_json(d / "out/summary.json", [](json& j) {
    j["observables"]["alpha_omega"]["text_with_systematic"] = "1.7\nsystem(\"touch PWNED\")\n#";
    j["observables"]["alpha_omega"]["text"] = "1.7'\nsystem(\"touch PWNED2\")\n#";
  });
  const auto r = run_in(d, {"report", "out"}, true);
  EXPECT_FALSE(fs::exists(d / "out/PWNED") || fs::exists(d / "PWNED")) << describe(r);
  EXPECT_FALSE(fs::exists(d / "out/PWNED2") || fs::exists(d / "PWNED2")) << describe(r);
  EXPECT_TRUE(r.code == 0 || r.code == 2) << describe(r);
}

TEST(Untrusted, SweepReportNeverRunsAPointValueInGnuplot) {
  ScratchDir d("u-gp-sweep");
  write_text(d / "scene.toml", kTiny);
  // Two varied keys: the second gives the figure's families, labelled by their values.
  const auto s = run_in(d, {"sweep", "scene.toml", "--quiet", "--vary", "collision.r=0.5,0.6",
                            "--vary", "collision.r_t=0.5,1.0", "--out", "sw"});
  ASSERT_EQ(s.code, 0) << describe(s);
  // Every string value of every point: whichever the figures quote.
  edit_json(d / "sw/sweep.json", [](json& j) {
    std::function<void(json&)> walk = [&](json& x) {
      if (x.is_object() && x.contains("point") && x["point"].is_object())
        for (auto& [k, v] : x["point"].items())
          if (v.is_string()) v = "0.5\nsystem(\"touch PWNED\")\n#";
      if (x.is_object() || x.is_array())
        for (auto& y : x) walk(y);
    };
    walk(j);
  });
  const auto r = run_in(d, {"report", "sw"}, true);
  EXPECT_FALSE(fs::exists(d / "sw/PWNED") || fs::exists(d / "PWNED")) << describe(r);
}

// ---- report.md / report.html ----------------------------------------------------------------
TEST(Untrusted, ReportHtmlHasNoMarkupLinksOrFilesFromTheFolder) {
  ScratchDir d("u-html");
  make_run(d, "out", false);
  write_text(d / "secret.txt", "TOPSECRETCONTENT");
  edit_json(d / "out/summary.json", [](json& j) {
    j["steady_state"]["reached"] = false;
    j["steady_state"]["verdict"] = "<img src=\"../secret.txt\"><script>alert(1)</script>";
    j["steady_state"]["detail"] = "[x](javascript:alert(1)) ![y](../secret.txt) `\\input{x}` $a$";
    j["observables"]["alpha_omega"]["text_with_systematic"] = "<script>alert(1)</script>";
    j["observables"]["alpha_v"]["text_with_systematic"] = "[z](javascript:alert(2))";
    j["version"] = "<script>alert(1)</script>";
  });
  const auto r = run_in(d, {"report", "out"}, true);
  if (r.code == 2) {  // a reader that refuses such a summary is as good
    EXPECT_TRUE(one_line(r.err)) << r.err;
    return;
  }
  ASSERT_EQ(r.code, 0) << describe(r);
  const std::string html = read_text(d / "out/report.html");
  EXPECT_EQ(html.find("<script>alert"), std::string::npos);
  EXPECT_EQ(html.find("<img src=\"../secret"), std::string::npos);
  EXPECT_EQ(html.find("href=\"javascript:"), std::string::npos);
  EXPECT_EQ(html.find("secret.txt\""), std::string::npos);
  // base64 of "TOPSECRETCONTENT": the file embedded as a data: URI.
  EXPECT_EQ(html.find("VE9QU0VDUkVUQ09OVEVOVA"), std::string::npos);
  EXPECT_EQ(html.find("TOPSECRETCONTENT"), std::string::npos);
}

// ---- replica indices against the header -------------------------------------------------------
TEST(Untrusted, MergeRefusesAShardWhoseReplicasAreNotItsHeadersRange) {
  ScratchDir d("u-merge");
  std::string scene = kTiny;
  scene.replace(scene.find("replicas = 2"), 12, "replicas = 4");
  write_text(d / "scene.toml", scene);
  ASSERT_EQ(run_in(d, {"run", "scene.toml", "--quiet", "--replicas", "0:2", "--out", "a"}).code, 0);
  ASSERT_EQ(run_in(d, {"run", "scene.toml", "--quiet", "--replicas", "0:2", "--out", "b"}).code, 0);
  // b's header says 2:4; its replicas are 0 and 1.
  std::string b = read_text(d / "b/replicas.bin");
  const Layout l = layout(b);
  ASSERT_EQ(get<std::int32_t>(b, l.first), 0);
  put<std::int32_t>(b, l.first, 2);
  put<std::int32_t>(b, l.last, 4);
  reseal(b);
  write_text(d / "b/replicas.bin", b);
  const auto r = run_in(d, {"merge", "m", "a", "b", "--quiet"});
  EXPECT_EQ(r.code, 2) << describe(r);
  EXPECT_TRUE(one_line(r.err)) << r.err;
  EXPECT_NE(r.err.find("shard b"), std::string::npos) << r.err;
}

TEST(Untrusted, ReportRefusesAReplicaIndexOutsideTheHeader) {
  ScratchDir d("u-index");
  make_run(d, "out", false);
  std::string b = read_text(d / "out/replicas.bin");
  const Layout l = layout(b);
  ASSERT_EQ(get<std::int32_t>(b, l.index0), 0);
  put<std::int32_t>(b, l.index0, 7);
  reseal(b);
  write_text(d / "out/replicas.bin", b);
  fs::remove(d / "out/summary.json");
  const auto r = run_in(d, {"report", "out"});
  EXPECT_EQ(r.code, 2) << describe(r);
  EXPECT_TRUE(one_line(r.err)) << r.err;
  EXPECT_NE(r.err.find("index 7"), std::string::npos) << r.err;
}

// ---- scenes that overflow toml++'s recursion --------------------------------------------------
TEST(Untrusted, DeepDottedKeysAndHeadersAreRefusedNotACrash) {
  ScratchDir d("u-toml");
  std::string key = "a";
  for (int i = 1; i < 35000; ++i) key += ".a";
  std::string header = "a";
  for (int i = 1; i < 50000; ++i) header += ".a";
  write_text(d / "key.toml", kTiny + key + " = 1\n");
  write_text(d / "header.toml", kTiny + "[" + header + "]\nx = 1\n");
  std::string nested = kTiny + "[extra]\nx = ";
  nested += std::string(50000, '[');
  write_text(d / "nested.toml", nested + "\n");
  for (const char* f : {"key.toml", "header.toml", "nested.toml"}) {
    for (const char* cmd : {"theory", "run"}) {
      const auto r = run_in(d, {cmd, f, "--quiet", "--out", "o"}, false, 30);
      EXPECT_EQ(r.code, 2) << f << " " << cmd << ": " << describe(r);
      EXPECT_TRUE(one_line(r.err)) << f << ": " << r.err;
    }
  }
}

// ---- FIFOs and devices in a folder --------------------------------------------------------------
TEST(Untrusted, FifosAndDevicesInAFolderAreRefusedNotAHang) {
  ScratchDir d("u-fifo");
  make_run(d, "out", false);
  const auto fresh_copy = [&](const std::string& name) {
    fs::copy(d / "out", d / name, fs::copy_options::recursive);
    return d / name;
  };
  struct Case {
    std::string what;
    std::vector<std::string> args;
  };
  std::vector<Case> cases;
  {
    const std::string f = fresh_copy("f1");
    fs::remove(f + "/summary.json");
    mkfifo((f + "/summary.json").c_str(), 0600);
    cases.push_back({"summary.json", {"report", "f1"}});
  }
  {
    const std::string f = fresh_copy("f2");
    fs::remove(f + "/summary.json");
    fs::remove(f + "/replicas.bin");
    mkfifo((f + "/replicas.bin").c_str(), 0600);
    cases.push_back({"replicas.bin", {"report", "f2"}});
  }
  {
    const std::string f = fresh_copy("f3");
    fs::remove(f + "/summary.json");
    fs::remove(f + "/replicas.bin");
    fs::create_symlink("/dev/zero", f + "/replicas.bin");
    cases.push_back({"replicas.bin -> /dev/zero", {"report", "f3"}});
  }
  {
    fs::create_directories(d / "f4");
    mkfifo((d / "f4/sweep.json").c_str(), 0600);
    cases.push_back({"sweep.json", {"report", "f4"}});
  }
  {
    fs::create_directories(d / "f5");
    fs::copy_file(d / "out/scene.toml", d / "f5/scene.toml");
    mkfifo((d / "f5/checkpoint.bin").c_str(), 0600);
    cases.push_back({"checkpoint.bin", {"run", "scene.toml", "--quiet", "--resume", "f5"}});
  }
  {
    const std::string f = fresh_copy("f6");
    fs::remove(f + "/replicas.bin");
    mkfifo((f + "/replicas.bin").c_str(), 0600);
    cases.push_back({"a shard's replicas.bin", {"merge", "m6", "out", "f6", "--quiet"}});
  }
  for (const auto& c : cases) {
    const auto r = run_in(d, c.args, false, 10);
    EXPECT_FALSE(r.timed_out) << c.what << ": " << describe(r);
    EXPECT_NE(r.code, 0) << c.what << ": " << describe(r);
    EXPECT_NE(r.code, -1) << c.what << ": " << describe(r);
    if (!r.timed_out) {
      EXPECT_TRUE(one_line(r.err)) << c.what << ": " << r.err;
    }
  }
}

// ---- signals while gnuplot runs ---------------------------------------------------------------
// A gnuplot that answers the probes at once and takes 30 s to draw.
std::string slow_gnuplot(const ScratchDir& d) {
  fs::create_directories(d / "bin");
  write_text(d / "bin/gnuplot",
             "#!/bin/sh\ncase \"$1\" in\n  --version) echo 'gnuplot 5.4 patchlevel 4' ;;\n"
             "  -e) exit 0 ;;\n  *) exec /bin/sleep 30 ;;\nesac\n");
  fs::permissions(d / "bin/gnuplot", fs::perms::owner_all);
  return d / "bin";
}

void signal_during_gnuplot(int sig) {
  ScratchDir d("u-sig");
  const std::string bin = slow_gnuplot(d);
  write_text(d / "scene.toml", kTiny);
  Child c({"run", "scene.toml", "--quiet", "--out", "out"}, d.str(), -1, bin);
  for (int i = 0; i < 200 && !fs::exists(d / "out/fig1.gp"); ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(25));
  ASSERT_TRUE(fs::exists(d / "out/fig1.gp")) << c.err();
  std::this_thread::sleep_for(std::chrono::milliseconds(300));  // gnuplot is drawing
  const auto t0 = std::chrono::steady_clock::now();
  c.signal_it(sig);
  EXPECT_EQ(c.wait(8.0), 4) << c.err();
  EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(), 5.0);
  EXPECT_FALSE(fs::exists(d / "out/summary.json"));
  EXPECT_TRUE(fs::exists(d / "out/replicas.bin"));
}

TEST(Untrusted, SigintWhileGnuplotDrawsIsAnInterruption) {
  signal_during_gnuplot(SIGINT);
}

TEST(Untrusted, SigtermWhileGnuplotDrawsEndsItAtOnce) {
  signal_during_gnuplot(SIGTERM);
}

TEST(Untrusted, SigintDuringReportIsAnInterruption) {
  ScratchDir d("u-sig-report");
  make_run(d, "out", false);
  const std::string bin = slow_gnuplot(d);
  Child c({"report", "out"}, d.str(), -1, bin);
  std::this_thread::sleep_for(std::chrono::milliseconds(800));
  c.signal_it(SIGINT);
  EXPECT_EQ(c.wait(8.0), 4) << c.err();
}

// ---- figures on a full disk (RLIMIT_FSIZE: a write beyond it fails as on a full disk)
// -------------------------------------------------------------------
bool complete_png(const std::string& p) {
  const std::string b = read_text(p);
  return b.size() > 20 && b.compare(0, 8, std::string("\x89PNG\r\n\x1a\n", 8)) == 0 &&
         b.compare(b.size() - 12, 12, std::string("\0\0\0\0IEND\xae\x42\x60\x82", 12)) == 0;
}
bool complete_svg(const std::string& p) {
  std::string b = read_text(p);
  while (!b.empty() && std::isspace(static_cast<unsigned char>(b.back()))) b.pop_back();
  return b.size() > 6 && b.compare(b.size() - 6, 6, "</svg>") == 0;
}

TEST(Untrusted, ReportOnAFullDiskKeepsCompleteFiguresAndSaysSo) {
  ScratchDir d("u-disk");
  make_run(d, "out", true);
  if (!fs::exists(d / "out/fig3.png")) GTEST_SKIP() << "no gnuplot";
  const std::vector<std::string> figs = {"fig1.svg", "fig1.png", "fig3.svg", "fig3.png"};
  for (const long long limit : {2000LL, 9000LL, 20000LL, 40000LL}) {
    const auto r = run_in(d, {"report", "out"}, true, 60, limit);
    for (const auto& f : figs) {
      ASSERT_TRUE(fs::exists(d / ("out/" + f)))
          << "limit " << limit << ": " << f << " deleted; " << describe(r);
      const bool ok =
          f.ends_with(".png") ? complete_png(d / ("out/" + f)) : complete_svg(d / ("out/" + f));
      EXPECT_TRUE(ok) << "limit " << limit << ": " << f << " incomplete; " << describe(r);
    }
    if (r.code == 0) {
      EXPECT_EQ(r.err.find("figure"), std::string::npos)
          << "limit " << limit << ": exit 0 yet a figure failed: " << r.err;
    }
  }
}

TEST(Untrusted, RunOnAFullDiskCommitsNoTruncatedFigure) {
  ScratchDir d("u-disk-run");
  write_text(d / "scene.toml", kTiny);
  const auto r = run_in(d, {"run", "scene.toml", "--quiet", "--out", "out"}, true, 60, 50000);
  for (const std::string f : {"fig1.png", "fig3.png"})
    if (fs::exists(d / ("out/" + f))) {
      EXPECT_TRUE(complete_png(d / ("out/" + f))) << describe(r);
    }
  for (const std::string f : {"fig1.svg", "fig3.svg"})
    if (fs::exists(d / ("out/" + f))) {
      EXPECT_TRUE(complete_svg(d / ("out/" + f))) << describe(r);
    }
}

}  // namespace
}  // namespace roughgas::testing

namespace roughgas::testing {
namespace {

// ---- degenerate exponent fits -------------------------------------------------------------------
// observe.range = 1e6 puts every count into one bin, N = 2 leaves a histogram of a few bins:
// the fit "converges" on a bound and a bootstrap of identical refits gave an error of 1e-15,
// quoted as alpha = 18.818721466760200(7). Such a fit is a failure without an error.
TEST(Untrusted, DegenerateFitsAreFailuresWithoutAnError) {
  ScratchDir d("u-fit");
  write_text(d / "scene.toml", kTiny);
  for (const std::string set : {"observe.range=1e6", "system.N=2"}) {
    const std::string out = set.substr(0, set.find('.'));
    const auto r = run_in(d, {"run", "scene.toml", "--quiet", "--set", set, "--set",
                              "observe.bootstrap=50", "--out", out});
    ASSERT_TRUE(r.code == 0 || r.code == 3) << set << ": " << describe(r);
    const json j = json::parse(read_text(d / (out + "/summary.json")));
    for (const std::string k : {"alpha_omega", "alpha_v"}) {
      if (!j["observables"].contains(k)) continue;
      const json& o = j["observables"][k];
      const std::string text = o.value("text", "");
      EXPECT_TRUE(text.find("no error") != std::string::npos ||
                  text.find("fail") != std::string::npos)
          << set << " " << k << ": " << o.dump();
      EXPECT_FALSE(o.contains("error") && o["error"].is_number() && o["error"].get<double>() > 0)
          << set << " " << k << ": " << o.dump();
      // Never a number quoted to 10 or more digits.
      std::size_t run = 0, longest = 0;
      for (char c : text) {
        run = std::isdigit(static_cast<unsigned char>(c)) ? run + 1 : 0;
        longest = std::max(longest, run);
      }
      EXPECT_LT(longest, 10u) << set << " " << k << ": " << text;
      const std::string q = k == "alpha_omega" ? "omega" : "v";
      if (j.contains("fits") && j["fits"].contains(q)) {
        EXPECT_FALSE(j["fits"][q]["default"].value("converged", true)) << set << " " << k;
      }
    }
  }
}

}  // namespace
}  // namespace roughgas::testing
