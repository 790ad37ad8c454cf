#include "scene/parser.hpp"

#include <sys/stat.h>
#include <unistd.h>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <limits>
#include <map>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

namespace roughgas::app {
namespace {

// A valid scene as key -> TOML value text, rendered grouped by table; tests replace one key.
using KeyValues = std::map<std::string, std::string>;

const KeyValues kBase = {
    {"system.N", "1024"},
    {"system.area_fraction", "0.34"},
    {"collision.r", "0.1"},
    {"collision.r_t", "1.0"},
};

std::string render(const KeyValues& kv) {
  std::map<std::string, std::vector<std::string>> tables;
  for (const auto& [key, value] : kv) {
    const auto dot = key.rfind('.');
    tables[key.substr(0, dot)].push_back(key.substr(dot + 1) + " = " + value);
  }
  std::string out;
  for (const auto& [t, lines] : tables) {
    out += "[" + t + "]\n";
    for (const auto& l : lines) out += l + "\n";
  }
  return out;
}

std::string with(const std::string& key, const std::string& value) {
  KeyValues kv = kBase;
  kv[key] = value;
  return render(kv);
}

// The message of the InputError that parsing throws (fails the test if none is thrown).
std::string error_of(const std::string& toml, const std::vector<std::string>& sets = {}) {
  try {
    parse_scene_string(toml, sets);
  } catch (const InputError& e) {
    const std::string what = e.what();
    EXPECT_EQ(what.find('\n'), std::string::npos) << what;
    EXPECT_FALSE(what.empty());
    return what;
  }
  ADD_FAILURE() << "no InputError for:\n" << toml;
  return "";
}

struct BadValue {
  std::string key, value, expected;
};

void PrintTo(const BadValue& b, std::ostream* os) {
  *os << b.key << " = " << b.value;
}

class Validation : public ::testing::TestWithParam<BadValue> {};

// Each row: the file says KEY = VALUE; the message must name the key and the allowed range.
TEST_P(Validation, InFileIsRefusedWithKeyAndRange) {
  const auto& p = GetParam();
  const std::string msg = error_of(with(p.key, p.value));
  EXPECT_NE(msg.find(p.expected), std::string::npos) << msg;
  EXPECT_NE(msg.find("(at scene:"), std::string::npos) << msg;
}

// The same value given with --set is validated the same way and says where it came from.
TEST_P(Validation, ThroughSetIsRefusedTheSameWay) {
  const auto& p = GetParam();
  const std::string set = p.key + "=" + p.value;
  const std::string msg = error_of(render(kBase), {set});
  EXPECT_NE(msg.find(p.expected), std::string::npos) << msg;
  EXPECT_NE(msg.find("(from --set " + set + ")"), std::string::npos) << msg;
}

INSTANTIATE_TEST_SUITE_P(
    Rules, Validation,
    ::testing::Values(
        BadValue{"collision.r", "1.5", "collision.r = 1.5 is out of range: allowed 0 <= r <= 1"},
        BadValue{"collision.r", "-0.1", "collision.r = -0.1 is out of range: allowed 0 <= r <= 1"},
        BadValue{"collision.r", "nan", "collision.r = nan is out of range: allowed 0 <= r <= 1"},
        BadValue{"collision.r", "inf", "collision.r = inf is out of range"},
        BadValue{"collision.r", "\"x\"",
                 "collision.r = \"x\" has the wrong type: expected a number 0 <= r <= 1, got a "
                 "string"},
        BadValue{"collision.r", "true", "collision.r = true has the wrong type"},
        BadValue{"collision.r_t", "1.1",
                 "collision.r_t = 1.1 is out of range: allowed -1 <= r_t <= 1"},
        BadValue{"collision.r_t", "-1.5",
                 "collision.r_t = -1.5 is out of range: allowed -1 <= r_t <= 1"},
        BadValue{"collision.tc", "-1",
                 "collision.tc = -1 is out of range: allowed 0 <= tc <= 1e+12"},
        BadValue{"system.q", "0", "system.q = 0 is out of range: allowed 1e-06 <= q <= 1"},
        BadValue{"system.q", "-1", "system.q = -1 is out of range: allowed 1e-06 <= q <= 1"},
        BadValue{"system.q", "1.5", "system.q = 1.5 is out of range: allowed 1e-06 <= q <= 1"},
        // Denormal sizes ran for minutes without end: bad input.
        BadValue{"system.q", "4.9e-324",
                 "system.q = 5e-324 is out of range: allowed 1e-06 <= q <= 1"},
        BadValue{"system.q", "1e-310",
                 "system.q = 1e-310 is out of range: allowed 1e-06 <= q <= 1"},
        BadValue{"system.area_fraction", "1e-310",
                 "system.area_fraction = 1e-310 is out of range: allowed 1e-06 <= area_fraction "
                 "<= 0.85"},
        BadValue{"system.N", "1", "system.N = 1 is out of range: allowed N >= 2"},
        BadValue{"system.N", "-5", "system.N = -5 is out of range: allowed N >= 2"},
        BadValue{"system.N", "1.5", "system.N = 1.5 has the wrong type: expected an integer"},
        BadValue{"system.N", "1e30", "system.N = 1e+30 is out of range: expected an integer"},
        BadValue{"system.N", "99999999999",
                 "system.N = 99999999999 is out of range: allowed 2 <= N <= 2147483647"},
        BadValue{"system.N", "\"many\"", "system.N = \"many\" has the wrong type"},
        BadValue{"system.N", "[1, 2]", "system.N = [...] has the wrong type"},
        BadValue{
            "system.area_fraction", "0",
            "system.area_fraction = 0 is out of range: allowed 1e-06 <= area_fraction <= 0.85"},
        BadValue{"system.area_fraction", "-0.1",
                 "system.area_fraction = -0.1 is out of range: allowed 1e-06 <= area_fraction"},
        BadValue{"system.area_fraction", "0.907",
                 "system.area_fraction = 0.907 is at/above close packing π/(2√3) ≈ 0.9069"},
        BadValue{"system.area_fraction", "0.95",
                 "system.area_fraction = 0.95 is at/above close packing π/(2√3) ≈ 0.9069"},
        BadValue{"system.area_fraction", "0.87",
                 "system.area_fraction = 0.87 cannot be prepared: the lattice start supports "
                 "area_fraction <= 0.85"},
        BadValue{"driving.rotational.f_dr", "0",
                 "driving.rotational.f_dr = 0 is out of range: allowed 1e-12 <= f_dr <= 1e+12"},
        BadValue{"driving.rotational.T_dr", "0",
                 "driving.rotational.T_dr = 0 is out of range: allowed 1e-12 <= T_dr <= 1e+12"},
        BadValue{"driving.rotational.T_dr", "2e12", "driving.rotational.T_dr = 2e+12 is out"},
        BadValue{"driving.translational.f_dr", "-3",
                 "driving.translational.f_dr = -3 is out of range"},
        BadValue{"driving.translational.T_dr", "0",
                 "driving.translational.T_dr = 0 is out of range"},
        BadValue{"initial.T_tr", "0", "initial.T_tr = 0 is out of range: allowed 1e-12 <= T_tr"},
        BadValue{"initial.T_rot", "-1", "initial.T_rot = -1 is out of range"},
        BadValue{"run.equilibrate", "2e9",
                 "run.equilibrate = 2e+09 is out of range: allowed 0 <= equilibrate <= 1e+09"},
        BadValue{"run.equilibrate", "-1",
                 "run.equilibrate = -1 is out of range: allowed 0 <= equilibrate <= 1e+09"},
        BadValue{"run.sample", "0", "run.sample = 0 is out of range: allowed 0 < sample <= 1e+09"},
        BadValue{"run.samples", "1", "run.samples = 1 is out of range: allowed samples >= 4"},
        BadValue{"run.samples", "10.5", "run.samples = 10.5 has the wrong type"},
        BadValue{"run.replicas", "0", "run.replicas = 0 is out of range: allowed replicas >= 1"},
        BadValue{"run.seed", "-1", "run.seed = -1 is out of range: allowed seed >= 0"},
        BadValue{"run.seed", "\"abc\"", "run.seed = \"abc\" is not a seed"},
        BadValue{"run.seed", "\"18446744073709551616\"", "is not a seed"},
        BadValue{"run.seed", "0.5", "run.seed = 0.5 has the wrong type: expected an integer"},
        BadValue{"observe.bins", "1",
                 "observe.bins = 1 is out of range: allowed 2 <= bins <= 100000"},
        BadValue{"observe.bins", "100001", "observe.bins = 100001 is out of range"},
        BadValue{"observe.range", "0",
                 "observe.range = 0 is out of range: allowed 0 < range <= 1e+06"},
        BadValue{"observe.snapshot", "1",
                 "observe.snapshot = 1 has the wrong type: expected true or false, got an integer"},
        BadValue{"observe.histograms", "[\"w\"]",
                 "observe.histograms: unknown histogram \"w\": allowed \"omega\", \"v\""},
        BadValue{"observe.histograms", "[\"vx\"]", "(did you mean \"v\"?)"},
        BadValue{"observe.histograms", "[1]", "observe.histograms: element 1 has the wrong type"},
        BadValue{"observe.histograms", "3", "observe.histograms = 3 has the wrong type"}));

TEST(SceneParser, UnknownKeySuggestsNearestKey) {
  EXPECT_NE(error_of(with("collision.rt", "1"))
                .find("unknown key collision.rt (did you mean collision.r_t?)"),
            std::string::npos);
  EXPECT_NE(error_of(with("system.n", "1")).find("(did you mean system.N?)"), std::string::npos);
  EXPECT_NE(error_of(with("system.nu", "0.3")).find("(did you mean system.area_fraction?)"),
            std::string::npos);
  EXPECT_NE(error_of(with("run.sampels", "3")).find("(did you mean run.samples?)"),
            std::string::npos);
  EXPECT_NE(error_of(with("observe.bin", "3")).find("(did you mean observe.bins?)"),
            std::string::npos);
  EXPECT_NE(
      error_of(with("driving.rotational.fdr", "3")).find("(did you mean driving.rotational.f_dr?)"),
      std::string::npos);
  // A key outside its table.
  EXPECT_NE(error_of("N = 5\n" + render(kBase)).find("unknown key N (did you mean system.N?)"),
            std::string::npos);
  // Nothing close: the valid keys of the table are listed.
  EXPECT_NE(error_of(with("collision.zzzzzz", "1"))
                .find("unknown key collision.zzzzzz (valid keys in [collision]: r, r_t, tc)"),
            std::string::npos);
}

TEST(SceneParser, UnknownTableSuggestsNearestTable) {
  EXPECT_NE(error_of(render(kBase) + "[colision]\nr = 1\n")
                .find("unknown table [colision] (did you mean [collision]?)"),
            std::string::npos);
  EXPECT_NE(error_of(render(kBase) + "[driving.rotation]\nf_dr = 1\n")
                .find("unknown table [driving.rotation] (did you mean [driving.rotational]?)"),
            std::string::npos);
  EXPECT_NE(error_of(render(kBase) + "[qqqqqqqq]\n")
                .find("unknown table [qqqqqqqq] (valid tables: "
                      "system, collision, driving, initial, "
                      "run, observe)"),
            std::string::npos);
  EXPECT_NE(error_of(render(kBase) + "[[run]]\n").find("run must be a table"), std::string::npos);
  EXPECT_NE(error_of("system = 5\n[collision]\nr = 1\nr_t = 1\n").find("system must be a table"),
            std::string::npos);
}

TEST(SceneParser, MissingRequiredKeys) {
  for (const auto& [key, expected] : std::map<std::string, std::string>{
           {"system.N", "missing required key system.N (an integer N >= 2)"},
           {"system.area_fraction",
            "missing required key system.area_fraction (a number 1e-06 <= area_fraction <= 0.85)"},
           {"collision.r", "missing required key collision.r (a number 0 <= r <= 1)"},
           {"collision.r_t", "missing required key collision.r_t (a number -1 <= r_t <= 1)"}}) {
    KeyValues kv = kBase;
    kv.erase(key);
    EXPECT_NE(error_of(render(kv)).find(expected), std::string::npos) << key;
  }
  EXPECT_NE(error_of("").find("missing required key system.N"), std::string::npos);
}

TEST(SceneParser, SyntaxErrorGivesLineAndColumn) {
  const std::string msg = error_of("[system]\nN = 1024\narea_fraction = = 0.3\n");
  EXPECT_EQ(msg.rfind("scene:3:", 0), 0u) << msg;
  EXPECT_NE(msg.find("TOML syntax error"), std::string::npos) << msg;
  EXPECT_NE(error_of("[system]\nN = 99999999999999999999999\n").find("scene:2:"),
            std::string::npos);
  EXPECT_NE(error_of("[system\n").find("TOML syntax error"), std::string::npos);
  // A duplicate key is a TOML error too.
  EXPECT_NE(error_of(render(kBase) + "[system]\nq = 0.5\n").find("TOML syntax error"),
            std::string::npos);
}

// toml++ recurses once per dotted-key part, header part and bracket level: tens of thousands
// overflowed the stack. Refused first, with the line and what is too deep; a handful is fine.
TEST(SceneParser, DeepKeysHeadersAndNestingAreRefusedNotACrash) {
  std::string key = "a", header = "a";
  for (int i = 1; i < 35000; ++i) key += ".a";
  for (int i = 1; i < 50000; ++i) header += ".a";
  const std::string base = render(kBase);
  const std::string k = error_of(base + key + " = 1\n");
  EXPECT_NE(k.find("more than 64 parts"), std::string::npos) << k;
  const std::string h = error_of(base + "[" + header + "]\n");
  EXPECT_NE(h.find("more than 64 parts"), std::string::npos) << h;
  const std::string n = error_of(base + "[extra]\nx = " + std::string(50000, '[') + "\n");
  EXPECT_NE(n.find("nested more than 64"), std::string::npos) << n;
  // Floats in an array and a few dotted parts are not counted as deep keys.
  const std::string ok = error_of(base + "[extra]\nx = [1.5, 2.5, 3.5, 4.5]\na.b.c = 1\n");
  EXPECT_EQ(ok.find("parts"), std::string::npos) << ok;
}

class SceneFile : public ::testing::Test {
 protected:
  std::filesystem::path dir =
      std::filesystem::temp_directory_path() / ("roughgas_app_test_" + std::to_string(::getpid()));
  void SetUp() override { std::filesystem::create_directories(dir); }
  void TearDown() override { std::filesystem::remove_all(dir); }
  std::string write(const std::string& name, const std::string& text) {
    const auto p = dir / name;
    std::ofstream(p) << text;
    return p.string();
  }
};

TEST_F(SceneFile, NameAndPathFromFile) {
  const std::string path = write("my_scene.toml", render(kBase));
  const Scene s = parse_scene_file(path, {});
  EXPECT_EQ(s.name, "my_scene");
  EXPECT_EQ(s.source_path, path);
  EXPECT_EQ(s.model.N, 1024);
}

TEST_F(SceneFile, ErrorsNameTheFile) {
  const std::string bad = write("bad.toml", "[system]\nN = \n");
  try {
    parse_scene_file(bad, {});
    FAIL();
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()).rfind(bad + ":2:", 0), 0u) << e.what();
  }
  const std::string range = write("range.toml", with("collision.r", "2"));
  try {
    parse_scene_file(range, {});
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("(at " + range + ":"), std::string::npos) << e.what();
  }
  const std::string missing = write("missing.toml", "[system]\nN = 4\n");
  try {
    parse_scene_file(missing, {});
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("missing required key system.area_fraction"),
              std::string::npos);
    EXPECT_NE(std::string(e.what()).find(" in " + missing), std::string::npos) << e.what();
  }
}

TEST_F(SceneFile, MissingOrUnreadableFile) {
  const std::string path = (dir / "nope.toml").string();
  try {
    parse_scene_file(path, {});
    FAIL();
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()),
              "cannot read scene file " + path + ": No such file or directory");
  }
  try {
    parse_scene_file(dir.string(), {});
    FAIL();
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()).rfind("cannot read scene file " + dir.string() + ": ", 0), 0u);
  }
}

// Only regular files are read: a FIFO would block open() (deaf to SIGINT), a device never
// ends. A symlink to a regular file is read as before.
TEST_F(SceneFile, OnlyRegularFilesAreRead) {
  const std::string fifo = (dir / "fifo.toml").string();
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  try {
    parse_scene_file(fifo, {});
    FAIL();
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()),
              "cannot read scene file " + fifo + ": it is a FIFO (named pipe), not a regular file");
  }
  try {
    parse_scene_file("/dev/zero", {});
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("not a regular file"), std::string::npos) << e.what();
  }
  const std::string real = write("real.toml", render(kBase));
  std::filesystem::create_symlink(real, dir / "link.toml");
  const Scene s = parse_scene_file((dir / "link.toml").string(), {});
  EXPECT_EQ(s.model.N, 1024);
  EXPECT_EQ(s.name, "link");
}

// N and area_fraction together set the box, which the cell grid must cover.
TEST(SceneParser, BoxBeyondTheCellGridIsRefused) {
  try {
    parse_scene_string(render(kBase), {"system.N=2000000000", "system.area_fraction=0.01"});
    FAIL();
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()).rfind("system.N = 2000000000 at system.area_fraction = 0.01 "
                                          "needs a box of side 792665",
                                          0),
              0u)
        << e.what();
    EXPECT_NE(std::string(e.what()).find("N / area_fraction must stay below"), std::string::npos);
  }
  EXPECT_NO_THROW(
      parse_scene_string(render(kBase), {"system.N=1000000000", "system.area_fraction=0.1"}));
}

TEST(SceneParser, DefaultsFilledIn) {
  const Scene s = parse_scene_string(render(kBase), {});
  const Scene def;
  EXPECT_EQ(s.name, "scene");
  EXPECT_EQ(s.model.N, 1024);
  EXPECT_EQ(s.model.area_fraction, 0.34);
  EXPECT_EQ(s.model.r, 0.1);
  EXPECT_EQ(s.model.r_t, 1.0);
  EXPECT_EQ(s.model.q, 0.4);
  EXPECT_EQ(s.model.tc, 0.0);
  EXPECT_FALSE(s.model.rotational);
  EXPECT_FALSE(s.model.translational);
  EXPECT_FALSE(s.initial_given);
  EXPECT_EQ(s.run.replicas, 16);
  EXPECT_EQ(s.run.seed, 1u);
  EXPECT_EQ(s.run.equilibrate, 200.0);
  EXPECT_EQ(s.run.sample, 1000.0);
  EXPECT_EQ(s.run.samples, 200);
  EXPECT_TRUE(s.observe.hist_omega);
  EXPECT_TRUE(s.observe.hist_v);
  EXPECT_EQ(s.observe.bins, 200);
  EXPECT_EQ(s.observe.range, 8.0);
  EXPECT_TRUE(s.observe.snapshot);
  EXPECT_EQ(s.run.replicas, def.run.replicas);
}

TEST(SceneParser, PresentTablesGetDefaults) {
  const Scene s =
      parse_scene_string(render(kBase) +
                             "[driving.rotational]\n[driving.translational]\nT_dr = 2\n[initial]\n"
                             "T_tr = 3\n",
                         {});
  ASSERT_TRUE(s.model.rotational);
  EXPECT_EQ(s.model.rotational->f_dr, 100.0);
  EXPECT_EQ(s.model.rotational->T_dr, 1.0);
  ASSERT_TRUE(s.model.translational);
  EXPECT_EQ(s.model.translational->f_dr, 100.0);
  EXPECT_EQ(s.model.translational->T_dr, 2.0);
  EXPECT_TRUE(s.initial_given);
  EXPECT_EQ(s.model.T_tr0, 3.0);
  EXPECT_EQ(s.model.T_rot0, 1.0);
}

TEST(SceneParser, NumbersAcceptIntegersAndIntegralFloats) {
  const Scene s = parse_scene_string(with("collision.r", "1") + "[run]\nseed = 0\n", {});
  EXPECT_EQ(s.model.r, 1.0);
  EXPECT_EQ(s.run.seed, 0u);
  EXPECT_EQ(parse_scene_string(with("system.N", "1e4"), {}).model.N, 10000);
  EXPECT_EQ(parse_scene_string(with("system.N", "2_048"), {}).model.N, 2048);
  EXPECT_EQ(parse_scene_string(with("collision.r_t", "-1"), {}).model.r_t, -1.0);
  EXPECT_EQ(parse_scene_string(with("system.area_fraction", "0.85"), {}).model.area_fraction, 0.85);
  const Scene big = parse_scene_string(with("run.seed", "\"18446744073709551615\""), {});
  EXPECT_EQ(big.run.seed, std::numeric_limits<std::uint64_t>::max());
}

TEST(SceneParser, HistogramsSelection) {
  auto hist = [](const std::string& v) {
    const Scene s = parse_scene_string(with("observe.histograms", v), {});
    return std::pair{s.observe.hist_omega, s.observe.hist_v};
  };
  EXPECT_EQ(hist("[]"), std::pair(false, false));
  EXPECT_EQ(hist("[\"v\"]"), std::pair(false, true));
  EXPECT_EQ(hist("[\"omega\"]"), std::pair(true, false));
  EXPECT_EQ(hist("[\"v\", \"omega\"]"), std::pair(true, true));
  EXPECT_EQ(hist("\"omega,v\""), std::pair(true, true));
}

TEST(SceneParser, OmegaHistogramWithoutRotationIsSkippedNotRefused) {
  const Scene s = parse_scene_string(with("collision.r_t", "-1"), {});
  EXPECT_TRUE(s.observe.hist_omega);
  EXPECT_FALSE(s.model.has_rotation());
  const auto j = scene_to_json(s);
  EXPECT_EQ(j["observe"]["skipped_histograms"], nlohmann::json::array({"omega"}));
  const auto rough = scene_to_json(parse_scene_string(render(kBase), {}));
  EXPECT_FALSE(rough["observe"].contains("skipped_histograms"));
}

TEST(SceneOverrides, SetWins) {
  const Scene s = parse_scene_string(
      with("run.seed", "7"),
      {"run.seed=3", "collision.r=0.5", "collision.r = 0.25", "observe.histograms=[\"v\"]",
       "observe.bins=50", "observe.snapshot=false", "system.N=2e3"});
  EXPECT_EQ(s.run.seed, 3u);
  EXPECT_EQ(s.model.r, 0.25);  // later --set wins
  EXPECT_FALSE(s.observe.hist_omega);
  EXPECT_TRUE(s.observe.hist_v);
  EXPECT_EQ(s.observe.bins, 50);
  EXPECT_FALSE(s.observe.snapshot);
  EXPECT_EQ(s.model.N, 2000);
}

TEST(SceneOverrides, BareWordsAreStrings) {
  const Scene s = parse_scene_string(render(kBase), {"observe.histograms=v"});
  EXPECT_FALSE(s.observe.hist_omega);
  EXPECT_TRUE(s.observe.hist_v);
  EXPECT_TRUE(parse_scene_string(render(kBase), {"observe.histograms=omega,v"}).observe.hist_omega);
  EXPECT_EQ(parse_scene_string(render(kBase), {"run.seed=18446744073709551615"}).run.seed,
            std::numeric_limits<std::uint64_t>::max());
  EXPECT_NE(error_of(render(kBase), {"system.N=lots"})
                .find("system.N = \"lots\" has the wrong type: expected an integer N >= 2, got a "
                      "string (from --set system.N=lots)"),
            std::string::npos);
}

TEST(SceneOverrides, CreateAndRemoveTables) {
  const Scene a = parse_scene_string(render(kBase), {"driving.rotational.f_dr=50"});
  ASSERT_TRUE(a.model.rotational);
  EXPECT_EQ(a.model.rotational->f_dr, 50.0);
  EXPECT_EQ(a.model.rotational->T_dr, 1.0);
  const Scene b = parse_scene_string(render(kBase), {"driving.translational=true"});
  ASSERT_TRUE(b.model.translational);
  EXPECT_EQ(b.model.translational->f_dr, 100.0);
  const Scene c = parse_scene_string(render(kBase) + "[driving.rotational]\nf_dr = 3\n",
                                     {"driving.rotational=false"});
  EXPECT_FALSE(c.model.rotational);
  const Scene d = parse_scene_string(render(kBase) + "[driving.rotational]\nf_dr = 3\n",
                                     {"driving.rotational={T_dr = 4}"});
  ASSERT_TRUE(d.model.rotational);
  EXPECT_EQ(d.model.rotational->f_dr, 100.0);
  EXPECT_EQ(d.model.rotational->T_dr, 4.0);
  EXPECT_TRUE(parse_scene_string(render(kBase), {"initial.T_rot=2"}).initial_given);
  EXPECT_NE(error_of(render(kBase), {"system=false"}).find("[system] is required"),
            std::string::npos);
  EXPECT_NE(error_of(render(kBase), {"driving.rotational=7"})
                .find("[driving.rotational] is a table: give true"),
            std::string::npos);
  EXPECT_NE(error_of(render(kBase), {"driving.rotational={f=1}"})
                .find("unknown key driving.rotational.f (did you mean driving.rotational.f_dr?)"),
            std::string::npos);
}

TEST(SceneOverrides, BadSetSyntaxAndUnknownKeys) {
  EXPECT_NE(error_of(render(kBase), {"collision.r"}).find("expected KEY=VALUE"), std::string::npos);
  EXPECT_NE(error_of(render(kBase), {"=3"}).find("expected KEY=VALUE"), std::string::npos);
  EXPECT_NE(error_of(render(kBase), {"collision.rt=0.5"})
                .find("--set collision.rt=0.5: unknown key collision.rt (did you mean "
                      "collision.r_t?)"),
            std::string::npos);
  EXPECT_NE(error_of(render(kBase), {"nu=0.5"}).find("(did you mean system.area_fraction?)"),
            std::string::npos);
  EXPECT_NE(error_of("system = 3\n", {"system.N=5"}).find("system is not a table"),
            std::string::npos);
}

void expect_round_trip(const Scene& s) {
  const std::string text = scene_to_toml(s);
  const Scene back = parse_scene_string(text, {}, s.name);
  EXPECT_TRUE(same_scene(s, back)) << text;
  auto json = scene_to_json(s);
  json.erase("source");  // the text has no path
  EXPECT_EQ(json, scene_to_json(back)) << text;
  EXPECT_EQ(scene_to_toml(back), text);
}

TEST(SceneWriters, TomlRoundTrip) {
  expect_round_trip(parse_scene_string(render(kBase), {}));
  expect_round_trip(parse_scene_string(
      render(kBase),
      {"system.q=0.6666666666666666", "collision.r=0.30000000000000004", "collision.tc=1e-7",
       "driving.rotational.f_dr=123.456", "driving.rotational.T_dr=1e-12",
       "driving.translational.T_dr=1e12", "initial.T_tr=0.1", "initial.T_rot=7", "run.replicas=3",
       "run.seed=18446744073709551615", "run.equilibrate=0", "run.sample=0.5", "run.samples=4",
       "observe.histograms=[]", "observe.bins=100000", "observe.range=3.25",
       "observe.snapshot=false", "system.N=2147483647"}));
  Scene s;  // built in code, not parsed
  s.model.N = 2;
  s.model.area_fraction = 1e-6;
  s.model.r = 0.0;
  s.model.r_t = -1.0;
  s.model.translational = engine::Driving{0.001, 5.0};
  s.observe.hist_v = false;
  s.run.seed = 9223372036854775808ull;  // just above int64: written as a string
  s.name = "code";
  expect_round_trip(s);
}

TEST(SceneWriters, JsonHasEveryKey) {
  const Scene s = parse_scene_string(
      render(kBase) + "[driving.rotational]\n[driving.translational]\n[initial]\n",
      {"observe.trajectory=true", "observe.msd=true"});  // msd: written only when on
  const auto j = scene_to_json(s);
  for (const auto& k : scene_keys()) {
    // Written only in 3D (tests/scene/test_keys.cpp covers them there).
    if (k.dimension == 3 || k.key == "system.dimension") continue;
    // A leaf with a presence of its own is written only when set (initial.configuration).
    if (!k.is_table() && k.presence.present && !k.presence.present(s)) continue;
    const std::string ptr = "/" + [&] {
      std::string p(k.key);
      for (auto& c : p)
        if (c == '.') c = '/';
      return p;
    }();
    EXPECT_TRUE(j.contains(nlohmann::json::json_pointer(ptr))) << k.key;
  }
  EXPECT_EQ(j["name"], "scene");
  EXPECT_EQ(j["system"]["N"], 1024);
  EXPECT_EQ(j["run"]["seed"], 1u);
  EXPECT_EQ(j["observe"]["histograms"], nlohmann::json::array({"omega", "v"}));
  // Absent optional tables stay absent.
  const auto bare = scene_to_json(parse_scene_string(render(kBase), {}));
  EXPECT_FALSE(bare.contains("driving"));
  EXPECT_FALSE(bare.contains("initial"));
  EXPECT_TRUE(bare.contains("run"));
}

TEST(SceneWriters, ReferenceMarkdownListsEveryKey) {
  const std::string md = scene_reference_markdown();
  EXPECT_EQ(md.rfind("| key | type | default | allowed | meaning |\n", 0), 0u);
  for (const auto& k : scene_keys())
    EXPECT_NE(md.find(k.type == KeyType::table ? "`[" + std::string(k.key) + "]`"
                                               : "`" + std::string(k.key) + "`"),
              std::string::npos)
        << k.key;
  EXPECT_NE(md.find("| `run.replicas` | integer | `16` | replicas >= 1 |"), std::string::npos)
      << md;
  EXPECT_NE(md.find("| `system.N` | integer | `required` | N >= 2 |"), std::string::npos);
  EXPECT_NE(md.find("| `driving.rotational.f_dr` | float | `100.0` |"), std::string::npos);
}

TEST(SceneKeys, TableIsConsistent) {
  for (const auto& k : scene_keys()) {
    EXPECT_EQ(find_scene_key(k.key), &k);
    const auto dot = k.key.rfind('.');
    if (dot != std::string_view::npos) {
      const KeySpec* parent = find_scene_key(k.key.substr(0, dot));
      ASSERT_NE(parent, nullptr) << k.key;
      EXPECT_EQ(parent->type, KeyType::table);
      EXPECT_LT(parent, &k) << "tables precede their keys";
    }
  }
  EXPECT_EQ(find_scene_key("collision.rt"), nullptr);
}

TEST(SceneFiles, ShippedScenesParse) {
  int count = 0;
  for (const auto& e : std::filesystem::recursive_directory_iterator(ROUGHGAS_SCENES_DIR)) {
    if (e.path().extension() != ".toml") continue;
    ++count;
    EXPECT_NO_THROW({
      const Scene s = parse_scene_file(e.path().string(), {});
      expect_round_trip(s);
    }) << e.path();
  }
  EXPECT_GE(count, 1);
}

TEST(SceneFiles, DemoIsSmallAndQuick) {
  const Scene s = parse_scene_file(std::string(ROUGHGAS_SCENES_DIR) + "/demo.toml", {});
  EXPECT_EQ(s.name, "demo");
  EXPECT_EQ(s.model.N, 1024);
  EXPECT_EQ(s.model.area_fraction, 0.34);
  EXPECT_EQ(s.model.r, 0.1);
  EXPECT_EQ(s.model.r_t, 1.0);
  EXPECT_TRUE(s.model.rotational);
  EXPECT_EQ(s.run.replicas, 16);
  // Collision events (two particles each) for the whole ensemble: a few seconds at ~2 M/s.
  const double events = s.run.replicas * s.model.N * (s.run.equilibrate + s.run.sample) / 2;
  EXPECT_LT(events, 30e6);
}

TEST(SplitValueList, RespectsBracketsAndQuotes) {
  using V = std::vector<std::string>;
  EXPECT_EQ(split_value_list("0.1, 0.5,0.9"), (V{"0.1", "0.5", "0.9"}));
  EXPECT_EQ(split_value_list("[\"v\"],[\"omega\", \"v\"]"), (V{"[\"v\"]", "[\"omega\", \"v\"]"}));
  EXPECT_EQ(split_value_list("{f_dr = 1, T_dr = 2},false"), (V{"{f_dr = 1, T_dr = 2}", "false"}));
  EXPECT_EQ(split_value_list("\"a,b\",c"), (V{"\"a,b\"", "c"}));
  EXPECT_EQ(split_value_list(""), (V{""}));
}

TEST(InputErrorText, IsOneLine) {
  const InputError e("a\nb\r\nc\td\x01");
  EXPECT_EQ(std::string(e.what()), "a b c d\\x01");
  // A quoted TOML key with a newline in it cannot break the line either.
  const std::string msg = error_of(render(kBase) + "[run]\n\"se\\ned\" = 1\n");
  EXPECT_NE(msg.find("unknown key run.se"), std::string::npos) << msg;
}

}  // namespace
}  // namespace roughgas::app

namespace roughgas::app {
namespace {

// toml++ 3.3 has undefined behaviour on some non-ASCII input (found by the fuzzer); the
// parser refuses non-ASCII outside comments before toml++ sees it, as a one-line syntax error.
TEST(SceneLexicalGuard, NonAsciiOutsideCommentsIsASyntaxError) {
  EXPECT_NE(error_of("\xcc\xaa")
                .find("scene:1:1: TOML syntax error: non-ASCII character U+032A "
                      "outside a comment"),
            std::string::npos);
  EXPECT_NE(error_of(render(kBase) + "[run]\nseed = 1\xc3\xa9\n")
                .find("scene:8:9: TOML syntax error: non-ASCII character U+00E9"),
            std::string::npos);
  for (const char* bad :
       {"s = \"\"\"\\\n\xc2\xa7\"\"\"\n", "x = \"\"\"\\\xd0\xa7\"\"\"\n",
        "x = \"\"\"\\ \xc3\xa9\"\"\"\n", "\"\xc3\xa9\" = 1\n", "x = 1'\xc3\xa9'\n",
        "x = [\"\xcf\x89\"]\n", "x = 1979-05-27'\xc3\xa9'\n"})
    EXPECT_NE(error_of(bad).find("non-ASCII character"), std::string::npos) << bad;
  EXPECT_NE(error_of("x = \"\xff\"\n").find("not valid UTF-8"), std::string::npos);
  EXPECT_NE(error_of("x = \"\xed\xa0\x80\"\n").find("not valid UTF-8"), std::string::npos);
  EXPECT_NE(error_of("# \xc3\x28\n").find("not valid UTF-8"), std::string::npos);
}

TEST(SceneLexicalGuard, NonAsciiInCommentsIsFine) {
  const std::string text = "# \u03bd = 0.34, \u03c0/(2\u221a3)\n" + render(kBase) +
                           "[observe]\nhistograms = [\"v\"] # \u03c3 \"\n"
                           "bins = 10 # \"\"\" \u00fc\n";
  EXPECT_FALSE(parse_scene_string(text, {}).observe.hist_omega);
  // '#' and quotes inside strings do not start a comment or end the string.
  EXPECT_NE(error_of(render(kBase) + "[run]\nseed = \"a\\\"# \xc3\xa9\"\n").find("non-ASCII"),
            std::string::npos);
  EXPECT_NE(error_of(render(kBase) + "[run]\nseed = '''#\n'''''\n").find("is not a seed"),
            std::string::npos);
  EXPECT_NE(
      error_of(render(kBase) + "[run]\nseed = \"\"\"a\\\n  #x\"\"\"\"\n").find("is not a seed"),
      std::string::npos);
}

}  // namespace
}  // namespace roughgas::app

namespace roughgas::app {
namespace {

TEST(SceneWriters, OddNamesStayWritable) {
  Scene s = parse_scene_string(render(kBase), {}, "bad\xff\nname\xc3\xa9");
  s.source_path = "dir\xfe/x.toml";
  EXPECT_NO_THROW((void)scene_to_json(s).dump());
  EXPECT_TRUE(same_scene(s, parse_scene_string(scene_to_toml(s), {}, s.name)));
}

}  // namespace
}  // namespace roughgas::app

namespace roughgas::app {
namespace {

TEST(SceneChoiceAndTargets, PhaseAcceptsItsNamesOnly) {
  EXPECT_EQ(parse_scene_string(render(kBase), {}).observe.phase, SnapshotPhase::time);
  EXPECT_EQ(parse_scene_string(render(kBase), {"observe.phase=after_kick"}).observe.phase,
            SnapshotPhase::after_kick);
  const std::string msg = error_of(render(kBase), {"observe.phase=afterkick"});
  EXPECT_NE(msg.find("observe.phase"), std::string::npos) << msg;
  EXPECT_NE(msg.find("\"before_kick\""), std::string::npos) << msg;
  EXPECT_NE(msg.find("did you mean \"after_kick\""), std::string::npos) << msg;
  EXPECT_NE(error_of(render(kBase), {"observe.phase=3"}).find("observe.phase"), std::string::npos);
}

TEST(SceneChoiceAndTargets, TargetsParseAndRefuseNonsense) {
  const Scene s = parse_scene_string(render(kBase), {"run.target=alpha_omega=0.06, R = 1%"});
  ASSERT_EQ(s.run.target.size(), 2u);
  EXPECT_EQ(s.run.target[0], (Target{"alpha_omega", 0.06, false}));
  EXPECT_EQ(s.run.target[1], (Target{"R", 1.0, true}));
  EXPECT_DOUBLE_EQ(s.run.target[1].absolute(-3.0), 0.03);
  for (const char* bad : {"run.target=alpha=0.1", "run.target=R=0", "run.target=R=-1%",
                          "run.target=R", "run.target=R=150%", "run.target=R=nan"}) {
    const std::string msg = error_of(render(kBase), {bad});
    EXPECT_NE(msg.find("run.target"), std::string::npos) << bad << ": " << msg;
  }
}

TEST(SceneChoiceAndTargets, TrajectoryTableIsOptional) {
  EXPECT_FALSE(parse_scene_string(render(kBase), {}).observe.trajectory);
  const Scene s = parse_scene_string(render(kBase) + "[observe.trajectory]\nframes = 7\n", {});
  ASSERT_TRUE(s.observe.trajectory);
  EXPECT_EQ(s.observe.trajectory->frames, 7);
  EXPECT_NE(error_of(render(kBase) + "[observe.trajectory]\nframes = 0\n")
                .find("observe.trajectory.frames"),
            std::string::npos);
}

}  // namespace
}  // namespace roughgas::app

namespace roughgas::app {
namespace {

// The README's key reference is the generated table, verbatim: a key added to the table
// cannot be missing from the README.
TEST(SceneWriters, ReadmeKeyTableIsCurrent) {
  std::ifstream in(ROUGHGAS_SCENES_DIR "/../README.md");
  ASSERT_TRUE(in) << "README.md not found";
  const std::string readme((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const std::string md = scene_reference_markdown();
  EXPECT_NE(readme.find(md), std::string::npos) << "README.md's key table should read:\n" << md;
}

}  // namespace
}  // namespace roughgas::app
