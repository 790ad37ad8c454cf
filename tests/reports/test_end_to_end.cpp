// End-to-end: the real executable writes every report file, PNGs are real images, and every
// number in the report tables is the text of summary.json / sweep.json.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

const fs::path& work_dir() {
  static const fs::path d = [] {
    fs::path p = fs::temp_directory_path() / ("roughgas-reports-test-" + std::to_string(getpid()));
    fs::remove_all(p);
    fs::create_directories(p);
    return p;
  }();
  return d;
}

int run(const std::string& args, const std::string& env = "") {
  const std::string cmd =
      env + " " + ROUGHGAS_EXE + " " + args + " > " + (work_dir() / "last.log").string() + " 2>&1";
  const int st = std::system(cmd.c_str());
  return WIFEXITED(st) ? WEXITSTATUS(st) : -1;
}

std::string slurp(const fs::path& p) {
  std::ifstream f(p, std::ios::binary);
  std::stringstream s;
  s << f.rdbuf();
  return s.str();
}

json read_json(const fs::path& p) {
  return json::parse(slurp(p));
}

struct MdTable {
  std::vector<std::string> header;
  std::vector<std::vector<std::string>> rows;
};

std::vector<std::string> split_row(const std::string& line) {
  std::vector<std::string> cells;
  std::string cur;
  for (std::size_t i = 1; i < line.size(); ++i) {
    if (line[i] == '\\' && i + 1 < line.size() && line[i + 1] == '|') {
      cur += '|';
      ++i;
    } else if (line[i] == '|') {
      const auto a = cur.find_first_not_of(' '), b = cur.find_last_not_of(' ');
      cells.push_back(a == std::string::npos ? "" : cur.substr(a, b - a + 1));
      cur.clear();
    } else {
      cur += line[i];
    }
  }
  return cells;
}

std::vector<MdTable> tables(const std::string& md) {
  std::vector<MdTable> out;
  std::istringstream in(md);
  std::string line;
  bool open = false;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] != '|') {
      open = false;
      continue;
    }
    if (!open) {
      out.push_back({split_row(line), {}});
      open = true;
    } else if (line.find("---|") == std::string::npos) {
      out.back().rows.push_back(split_row(line));
    }
  }
  return out;
}

const MdTable* find_table(const std::vector<MdTable>& ts, const std::string& first_header,
                          const std::string& some_header) {
  for (const auto& t : ts)
    if (!t.header.empty() && t.header[0] == first_header &&
        std::find(t.header.begin(), t.header.end(), some_header) != t.header.end())
      return &t;
  return nullptr;
}

int column(const MdTable& t, const std::string& h) {
  for (std::size_t i = 0; i < t.header.size(); ++i)
    if (t.header[i] == h) return static_cast<int>(i);
  return -1;
}

std::string text_of(const json& s, const std::string& k) {
  if (!s["observables"].contains(k)) return "—";
  return s["observables"][k]["text"].get<std::string>();
}

// The run report's value column: fitted exponents with both errors where the summary has them.
std::string text_both_of(const json& s, const std::string& k) {
  if (s["observables"].contains(k) && s["observables"][k].contains("text_with_systematic"))
    return s["observables"][k]["text_with_systematic"].get<std::string>();
  return text_of(s, k);
}

void expect_png(const fs::path& p) {
  SCOPED_TRACE(p.string());
  const std::string b = slurp(p);
  ASSERT_GE(b.size(), 24u);
  EXPECT_EQ(b.substr(0, 8), std::string("\x89PNG\r\n\x1a\n", 8));
  EXPECT_EQ(b.substr(12, 4), "IHDR");
  const auto be32 = [&](std::size_t o) {
    return (unsigned(static_cast<unsigned char>(b[o])) << 24) |
           (unsigned(static_cast<unsigned char>(b[o + 1])) << 16) |
           (unsigned(static_cast<unsigned char>(b[o + 2])) << 8) |
           unsigned(static_cast<unsigned char>(b[o + 3]));
  };
  EXPECT_GT(be32(16), 0u);
  EXPECT_GT(be32(20), 0u);
}

void expect_nonempty(const fs::path& p) {
  EXPECT_TRUE(fs::exists(p) && fs::file_size(p) > 0) << p;
}

// The summary.json key of a quantity cell: "α_ω, exponent of ... `alpha_omega`", or
// "T_tr, translational temperature" where the symbol is the key.
std::string key_of_quantity(const std::string& cell) {
  if (const auto a = cell.find('`'); a != std::string::npos)
    return cell.substr(a + 1, cell.find('`', a + 1) - a - 1);
  return cell.substr(0, cell.find(','));
}

// A single-run report: the observables table shows exactly the summary's texts.
void expect_run_report_matches(const fs::path& dir) {
  const json s = read_json(dir / "summary.json");
  const auto ts = tables(slurp(dir / "report.md"));
  const MdTable* t = find_table(ts, "quantity", "value (error)");
  ASSERT_NE(t, nullptr) << dir;
  std::size_t seen = 0;
  for (const auto& row : t->rows) {
    ASSERT_GE(row.size(), 2u);
    const std::string key = key_of_quantity(row[0]);
    EXPECT_EQ(row[1], text_both_of(s, key)) << dir << " " << row[0];
    // The method is one word linking to its entry in the Methods section.
    ASSERT_GE(row.size(), 5u);
    EXPECT_EQ(row[4].rfind("[", 0), 0u) << row[4];
    EXPECT_NE(row[4].find("](#method-"), std::string::npos) << row[4];
    ++seen;
  }
  EXPECT_EQ(seen, s["observables"].size());
}

// A sweep report: one row per point, headline observables as in sweep.json.
void expect_sweep_report_matches(const fs::path& dir) {
  const json sw = read_json(dir / "sweep.json");
  const auto ts = tables(slurp(dir / "report.md"));
  const MdTable* t = find_table(ts, "point", "R");
  ASSERT_NE(t, nullptr) << dir;
  ASSERT_EQ(t->rows.size(), sw["points"].size());
  for (std::size_t i = 0; i < t->rows.size(); ++i)
    for (const auto& [k, h] :
         std::vector<std::pair<const char*, const char*>>{{"T_tr", "T_tr (T0)"},
                                                          {"T_rot", "T_rot (T0)"},
                                                          {"R", "R"},
                                                          {"collision_rate", "ω_c (ω0)"},
                                                          {"alpha_omega", "α_ω"},
                                                          {"alpha_v", "α_v"}})
      EXPECT_EQ(t->rows[i][column(*t, h)], text_both_of(sw["points"][i], k)) << dir << " " << k;
}

}  // namespace

TEST(EndToEnd, PaperTinyWritesEveryFileAndItsNumbersAreTheSummaries) {
  const fs::path d = work_dir() / "paper";
  ASSERT_EQ(run("paper --out " + d.string() + " --threads 2", "ROUGHGAS_PAPER_PLAN=tiny"), 0)
      << slurp(work_dir() / "last.log");
  for (const char* f :
       {"report.md", "report.html", "paper.json", "manifest.json", "paper_tables.tex",
        "fig1_data.csv", "fig2_temperature_vs_r.csv", "fig3_distributions.csv", "fig4_R_vs_rt.csv",
        "fig5_fdr.csv", "fig1-fig3/snapshot_figure.csv", "fig1-fig3/summary.json",
        "fig2/sweep.json", "fig2/sweep.csv", "fig4/sweep.json", "fdr/sweep.json",
        "fig1-fig3/results.tex", "fig2/sweep.tex"})
    expect_nonempty(d / f);
  for (const char* fig : {"fig1", "fig2", "fig3", "fig4", "fig5_fdr"}) {
    expect_nonempty(d / (std::string(fig) + ".gp"));
    expect_nonempty(d / (std::string(fig) + ".svg"));
    expect_png(d / (std::string(fig) + ".png"));
  }
  // The HTML is self-contained: images embedded, not linked.
  const std::string html = slurp(d / "report.html");
  EXPECT_NE(html.find("data:image/png;base64,"), std::string::npos);
  // LaTeX snippet uses siunitx.
  EXPECT_NE(slurp(d / "paper_tables.tex").find("\\num{"), std::string::npos);
  // Manifest fields.
  const json m = read_json(d / "manifest.json");
  for (const char* k : {"version", "compiler", "flags", "libraries", "seeds", "replicas",
                        "bootstrap_resamples", "methods", "wall_s", "cpu_s", "collisions"})
    EXPECT_TRUE(m.contains(k)) << k;

  expect_run_report_matches(d / "fig1-fig3");
  expect_sweep_report_matches(d / "fig2");
  expect_sweep_report_matches(d / "fig4");
  expect_sweep_report_matches(d / "fdr");

  // The top report's tables quote the same texts.
  const auto ts = tables(slurp(d / "report.md"));
  const json s13 = read_json(d / "fig1-fig3/summary.json");
  const MdTable* ta = find_table(ts, "quantity", "simulation");
  ASSERT_NE(ta, nullptr);
  // Fig. 3: each exponent with both errors, its fit window and goodness of fit; the core rows
  // come from the fit-range scan.
  for (const auto& row : ta->rows) {
    if (row[0].find(" (core)") != std::string::npos) {
      EXPECT_EQ(row[column(*ta, "fit window")], "|x| ≤ 2σ") << row[0];
      continue;
    }
    EXPECT_EQ(row[column(*ta, "simulation")], text_both_of(s13, row[0])) << row[0];
  }
  EXPECT_NE(column(*ta, "goodness of fit"), column(*ta, "simulation"));
  const json sw2 = read_json(d / "fig2/sweep.json");
  const MdTable* t2 = find_table(ts, "r", "R (MF)");
  ASSERT_NE(t2, nullptr);
  ASSERT_EQ(t2->rows.size(), sw2["points"].size());
  for (std::size_t i = 0; i < t2->rows.size(); ++i) {
    EXPECT_EQ(t2->rows[i][column(*t2, "R")], text_of(sw2["points"][i], "R"));
    EXPECT_EQ(t2->rows[i][column(*t2, "T_rot (T0)")], text_of(sw2["points"][i], "T_rot"));
  }
  const json sw4 = read_json(d / "fig4/sweep.json");
  const MdTable* t4 = find_table(ts, "r_t", "R (MF)");
  ASSERT_NE(t4, nullptr);
  ASSERT_EQ(t4->rows.size(), sw4["points"].size() + 1);  // + r_t = -1, not simulated
  EXPECT_EQ(t4->rows[0][1], "not simulated");
  for (std::size_t i = 0; i < sw4["points"].size(); ++i)
    EXPECT_EQ(t4->rows[i + 1][1], text_of(sw4["points"][i], "R"));
  const json swf = read_json(d / "fdr/sweep.json");
  const MdTable* tf = find_table(ts, "f_dr (ω0)", "ω_c (ω0)");
  ASSERT_NE(tf, nullptr);
  ASSERT_EQ(tf->rows.size(), swf["points"].size());
  for (std::size_t i = 0; i < tf->rows.size(); ++i)
    for (const auto& [k, h] :
         std::vector<std::pair<const char*, const char*>>{{"collision_rate", "ω_c (ω0)"},
                                                          {"T_tr", "T_tr (T0)"},
                                                          {"T_rot", "T_rot (T0)"},
                                                          {"R", "R"}})
      EXPECT_EQ(tf->rows[i][column(*tf, h)], text_of(swf["points"][i], k)) << k;
  EXPECT_NE(slurp(d / "report.md").find("agree"), std::string::npos);
}

TEST(EndToEnd, RunThenReportRebuildsTheSameReport) {
  const fs::path d = work_dir() / "run";
  ASSERT_EQ(run(std::string("run ") +
                ROUGHGAS_SOURCE_DIR
                "/scenes/demo.toml --threads 2 --quiet "
                "--replicas 2 --set system.N=144 --set run.sample=60 --set run.equilibrate=20 "
                "--set run.samples=20 --set observe.bootstrap=50 "
                "--set observe.particle_files=true --out " +
                d.string()),
            0)
      << slurp(work_dir() / "last.log");
  // Extended XYZ header OVITO reads, and the particles as CSV (asked for by particle_files).
  const std::string xyz = slurp(d / "snapshot.xyz");
  EXPECT_NE(xyz.find("Lattice=\""), std::string::npos);
  EXPECT_NE(xyz.find("Properties=species:S:1:pos:R:3"), std::string::npos);
  expect_nonempty(d / "fig1_snapshot.csv");
  // Every CSV starts with the same provenance line.
  const json s = read_json(d / "summary.json");
  const std::string prov = "# roughgas " + s["version"].get<std::string>() + "; scene ";
  for (const auto& e : fs::directory_iterator(d)) {
    if (e.path().extension() == ".csv") {
      EXPECT_EQ(slurp(e.path()).rfind(prov, 0), 0u) << e.path();
    }
  }
  const std::string first = slurp(d / "report.md");
  fs::remove(d / "report.md");
  fs::remove(d / "fig3.png");
  ASSERT_EQ(run("report " + d.string()), 0) << slurp(work_dir() / "last.log");
  // The same report, but for the manifest's wall time: the rebuild knows the first report's
  // time too.
  const auto without_wall = [](const std::string& md) {
    std::istringstream in(md);
    std::string out;
    for (std::string l; std::getline(in, l);)
      if (l.rfind("- wall time:", 0) != 0) out += l + "\n";
    return out;
  };
  EXPECT_EQ(without_wall(slurp(d / "report.md")), without_wall(first));
  expect_png(d / "fig3.png");
  expect_png(d / "fig1.png");
  expect_run_report_matches(d);
}

TEST(EndToEnd, CostErrorsFallWithBudget) {
  const fs::path d = work_dir() / "cost";
  const fs::path scene = work_dir() / "cost-scene.toml";
  std::ofstream(scene) << "[system]\nN = 144\narea_fraction = 0.34\nq = 0.4\n"
                          "[collision]\nr = 0.1\nr_t = 1.0\ntc = 1e-5\n"
                          "[driving.rotational]\nf_dr = 10.0\nT_dr = 10.0\n"
                          "[run]\nreplicas = 16\nseed = 3\nequilibrate = 30\nsample = 240\n"
                          "samples = 40\n[observe]\nbins = 100\n";
  ASSERT_EQ(run("cost " + scene.string() + " --threads 2 --quiet --target alpha_v=0.01 --out " +
                d.string()),
            0)
      << slurp(work_dir() / "last.log");
  const json c = read_json(d / "cost.json");
  ASSERT_EQ(c["levels"].size(), 5u);
  for (const char* k : {"T_rot", "R", "alpha_omega", "alpha_v"}) {
    const double first = c["levels"][0]["observables"][k]["error"].get<double>();
    const double last = c["levels"][4]["observables"][k]["error"].get<double>();
    EXPECT_LT(last, first) << k;
  }
  for (const char* k : {"T_rot", "R"}) EXPECT_LT(c["scaling"][k]["exponent"].get<double>(), 0.0);
  EXPECT_TRUE(c["scaling"]["alpha_v"].contains("target_cpu_s"));
  EXPECT_GE(c["knobs"].size(), 5u);
  expect_png(d / "fig_cost.png");
  expect_nonempty(d / "cost.csv");
  expect_nonempty(d / "report.html");
  // The budget table quotes the levels' texts.
  const auto ts = tables(slurp(d / "report.md"));
  const MdTable* t = find_table(ts, "level", "α_v");
  ASSERT_NE(t, nullptr);
  ASSERT_EQ(t->rows.size(), 5u);
  for (std::size_t i = 0; i < 5; ++i)
    for (const auto& [k, h] : std::vector<std::pair<const char*, const char*>>{
             {"T_rot", "T_rot (T0)"}, {"R", "R"}, {"alpha_omega", "α_ω"}, {"alpha_v", "α_v"}})
      EXPECT_EQ(t->rows[i][column(*t, h)], text_both_of(c["levels"][i], k)) << k;
}

namespace {

std::string command_output(const std::string& cmd) {
  std::string out;
  if (FILE* p = popen((cmd + " 2>/dev/null").c_str(), "r")) {
    char buf[4096];
    for (std::size_t n; (n = fread(buf, 1, sizeof buf, p)) > 0;) out.append(buf, n);
    pclose(p);
  }
  return out;
}

// One number of the check line the page script writes ("key=value;").
long check_number(const std::string& dom, const std::string& key) {
  const auto p = dom.find(key + "=");
  return p == std::string::npos ? -1 : std::strtol(dom.c_str() + p + key.size() + 1, nullptr, 10);
}

}  // namespace

// report.html in a real browser: headless Chromium at 1200 px loads every image, nothing is
// wider than the window, and the screenshot is saved beside the report.
TEST(EndToEnd, ReportHtmlRendersInChromium) {
  if (command_output("chromium --version").find("Chromium") == std::string::npos)
    GTEST_SKIP() << "chromium is not installed (Debian: apt-get install chromium); the "
                    "rendering check of report.html is skipped";
  const fs::path d = work_dir() / "html";
  ASSERT_EQ(run(std::string("run ") + ROUGHGAS_SOURCE_DIR +
                "/scenes/demo.toml --threads 2 --quiet --replicas 2 --set system.N=256 "
                "--set run.sample=60 --set run.equilibrate=20 --set run.samples=20 "
                "--set observe.bootstrap=50 --out " +
                d.string()),
            0)
      << slurp(work_dir() / "last.log");
  // A copy of the page with a script that reports what the browser laid out.
  std::string html = slurp(d / "report.html");
  const std::string script =
      "<script>window.addEventListener('load', function () {"
      "  var imgs = document.images, broken = 0;"
      "  for (var i = 0; i < imgs.length; i++)"
      "    if (!imgs[i].complete || imgs[i].naturalWidth === 0) broken++;"
      "  var w = window.innerWidth, wide = 0, all = document.body.getElementsByTagName('*');"
      "  for (var j = 0; j < all.length; j++) {"
      "    var r = all[j].getBoundingClientRect();"
      "    if (r.right > w + 1 && !(all[j].closest && all[j].closest('table'))) wide++;"
      "  }"
      "  var p = document.createElement('pre'); p.id = 'roughgas-check';"
      "  p.textContent = 'images=' + imgs.length + ';broken=' + broken + ';wide=' + wide +"
      "    ';scroll=' + document.documentElement.scrollWidth + ';inner=' + w +"
      "    ';height=' + document.documentElement.scrollHeight + ';';"
      "  document.body.appendChild(p);"
      "});</script>";
  const auto end = html.rfind("</body>");
  ASSERT_NE(end, std::string::npos);
  html.insert(end, script);
  const fs::path check = d / "report-check.html";
  std::ofstream(check) << html;
  const std::string chrome =
      "chromium --headless --no-sandbox --disable-gpu --hide-scrollbars "
      "--virtual-time-budget=5000 ";
  const std::string dom =
      command_output(chrome + "--window-size=1200,900 --dump-dom file://" + check.string());
  fs::remove(check);
  const auto at = dom.find("id=\"roughgas-check\">");
  ASSERT_NE(at, std::string::npos) << "the page script did not run";
  const std::string line = dom.substr(at, 200);
  EXPECT_GE(check_number(line, "images"), 2) << line;  // Fig. 1 and Fig. 3
  EXPECT_EQ(check_number(line, "broken"), 0) << line;
  EXPECT_EQ(check_number(line, "wide"), 0) << line;
  EXPECT_LE(check_number(line, "scroll"), check_number(line, "inner")) << line;
  // The whole page as one screenshot beside the report.
  const long height = std::max(900L, std::min(20000L, check_number(line, "height")));
  const fs::path shot = d / "report-screenshot.png";
  command_output(chrome + "--window-size=1200," + std::to_string(height) +
                 " --screenshot=" + shot.string() + " file://" + (d / "report.html").string());
  expect_png(shot);
}
