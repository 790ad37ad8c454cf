// roughgas._core: the compiled part of the Python module. It builds the runner's typed requests
// (app::SceneSource, app::RunRequest) as the command line does, so a scene loads, runs and
// writes its folder through the same code, and hands back what the CLI would write: summary.json's
// text and the replicas/histograms/timeseries CSVs. The pure-Python package (roughgas/__init__.py)
// turns those into dicts and numpy arrays, so a result read back from a folder (roughgas.load) and
// one made in memory are parsed by the same code.
//
// Threads: the simulation and the analysis run on a worker thread with the GIL released; the
// calling thread wakes every 50 ms, takes the GIL and lets Python run its signal handlers. A
// KeyboardInterrupt (Ctrl-C) raises the stop flag of the ensemble and of the fits, and is
// re-raised once the worker has stopped. Bad input (InputError) becomes ValueError with the
// command line's one-line message, its `--set KEY=VALUE` said as set["KEY"] = VALUE; an
// argument out of range (seed=-1) is a ValueError naming it and its range.
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <atomic>
#include <chrono>
#include <exception>
#include <filesystem>
#include <fstream>
#include <future>
#include <limits>
#include <optional>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "analysis/summarize.hpp"
#include "analysis/version.hpp"
#include "app/output_dir.hpp"
#include "app/runner.hpp"
#include "ensemble/ensemble.hpp"
#include "reports/report.hpp"
#include "reports/run_outputs.hpp"
#include "reports/summary_json.hpp"
#include "scene/input_error.hpp"
#include "scene/parser.hpp"
#include "serial/bytes.hpp"

namespace py = pybind11;
using namespace roughgas;

namespace {

// Raised by a KeyboardInterrupt seen while a worker runs (the worker's own exception).
struct Stopped : std::runtime_error {
  Stopped() : std::runtime_error("interrupted") {}
};

// Runs fn(stop) on a worker thread with the GIL released. Ctrl-C (Python's SIGINT handler,
// run here every 50 ms) sets stop; the KeyboardInterrupt is raised after the worker returns.
template <class Fn>
auto interruptible(Fn fn) -> decltype(fn(std::declval<const std::atomic<bool>&>())) {
  using R = decltype(fn(std::declval<const std::atomic<bool>&>()));
  std::atomic<bool> stop{false};
  std::packaged_task<R()> task([&] { return fn(stop); });
  auto result = task.get_future();
  PyObject *type = nullptr, *value = nullptr, *trace = nullptr;  // the pending signal's error
  {
    py::gil_scoped_release release;
    std::thread worker(std::move(task));
    while (result.wait_for(std::chrono::milliseconds(50)) != std::future_status::ready) {
      if (stop.load()) continue;
      py::gil_scoped_acquire acquire;
      if (PyErr_CheckSignals() != 0) {
        PyErr_Fetch(&type, &value, &trace);
        stop.store(true);
      }
    }
    worker.join();
  }
  if (type) {
    PyErr_Restore(type, value, trace);
    throw py::error_already_set();
  }
  return result.get();  // rethrows the worker's exception (InputError -> ValueError)
}

// The lock's holder for a folder the module writes.
app::ClaimOptions claim_options(const std::string& scene_path, bool replace) {
  app::ClaimOptions claim;
  if (!scene_path.empty()) claim.inputs = {scene_path};
  claim.replace = replace;
  claim.holder = {"python -m roughgas"};
  return claim;
}

// An integer argument in [lo, hi]; None: absent. Anything else is a ValueError naming the key
// and the range (not pybind's TypeError about C++ types).
template <class T>
std::optional<T> int_arg(const py::object& v, const char* key, T lo, T hi, const char* none) {
  if (v.is_none()) return std::nullopt;
  const std::string range = std::string(key) + " must be an integer " + std::to_string(lo) +
                            " <= " + key + " <= " + std::to_string(hi) + " (None: " + none + ")";
  if (!py::isinstance<py::int_>(v) || py::isinstance<py::bool_>(v))
    throw InputError(std::string(key) + " = " + std::string(py::repr(v)) + ": " + range);
  // Compared as Python ints, so no value (however large) wraps around.
  const py::int_ x(v);
  if (x < py::int_(lo) || x > py::int_(hi))
    throw InputError(std::string(key) + " = " + std::string(py::repr(v)) + ": " + range);
  return x.cast<T>();
}

// The scene of a call: a file or TOML text, with its overrides (as the CLI's --set, --replicas,
// --seed), checked before anything loads.
app::SceneSource scene_source(const std::string& path, const std::string& toml,
                              const std::string& name, const std::vector<std::string>& sets,
                              const py::object& replicas, const py::object& seed) {
  if (!path.empty() && !std::filesystem::exists(path))
    throw InputError("scene " + path + ": no such file");
  app::SceneSource src;
  src.path = path;
  src.toml = toml;
  src.name = name.empty() ? "scene" : name;
  src.sets = sets;
  src.replicas = int_arg<int>(replicas, "replicas", 1, std::numeric_limits<int>::max(),
                              "the scene's run.replicas");
  src.seed = int_arg<std::uint64_t>(seed, "seed", 0, std::numeric_limits<std::uint64_t>::max(),
                                    "the scene's run.seed");
  return src;
}

// A regular file only (serial/bytes.hpp: a FIFO or device put there is refused, not read).
std::string read_text(const std::string& path) {
  return read_text_file(path, std::size_t{1} << 30);
}

py::dict run_scene(const std::string& path, const std::string& toml, const std::string& name,
                   const std::vector<std::string>& sets, const py::object& replicas,
                   const py::object& seed, const py::object& threads, const std::string& out,
                   bool replace) {
  const auto src = scene_source(path, toml, name, sets, replicas, seed);
  app::RunRequest req;
  req.threads = int_arg<int>(threads, "threads", 1, 1 << 20, "all cores").value_or(0);
  req.scene = app::load_scene(src);
  req.dir = out;
  req.quiet = true;
  req.progress = false;
  req.checkpoint.on_signal = false;  // nothing resumes a Python call
  app::OutputFolder folder;
  if (!out.empty()) folder = app::claim_output_folder(out, claim_options(path, replace));
  struct Texts {
    std::string summary, replicas, histograms, timeseries;
  };
  Texts texts;
  try {
    texts = interruptible([&](const std::atomic<bool>& stop) {
      // The command line's runner, with this call's stop flag: the same files with out, none
      // without; run.target grows the ensemble as `roughgas run` does.
      app::RunRequest call = req;
      call.stop = &stop;
      std::vector<ReplicaResult> results;
      call.results_out = &results;
      app::RunOutcome outcome;
      try {
        outcome = app::run_into(call);
      } catch (const app::Interrupted&) {
        throw Stopped();
      }
      if (outcome.interrupted || stop.load()) throw Stopped();
      const analysis::Summary& summary = outcome.summary;
      // As written (with the report's cost) when there is a folder.
      const std::string summary_text =
          out.empty() ? reports::to_json(summary).dump() : read_text(out + "/summary.json");
      return Texts{summary_text, reports::replicas_csv(summary, results),
                   reports::histograms_csv(summary, results),
                   reports::timeseries_csv(summary, results)};
    });
  } catch (const InputError&) {
    folder.abandon();  // bad input leaves nothing behind, as on the command line
    throw;
  } catch (const py::error_already_set&) {
    folder.abandon();  // Ctrl-C: an empty folder this call made is removed again
    throw;
  }
  py::dict d;
  d["summary"] = texts.summary;
  d["replicas_csv"] = texts.replicas;
  d["histograms_csv"] = texts.histograms;
  d["timeseries_csv"] = texts.timeseries;
  return d;
}

// The resolved scene as summary.json's "scene" (JSON text): validation without running.
std::string resolve(const std::string& path, const std::string& toml, const std::string& name,
                    const std::vector<std::string>& sets, const py::object& replicas,
                    const py::object& seed) {
  return scene_to_json(app::load_scene(scene_source(path, toml, name, sets, replicas, seed)))
      .dump();
}

// `roughgas theory SCENE --set ...`: the same JSON text.
std::string theory_of(const std::string& path, const std::string& toml, const std::string& name,
                      const std::vector<std::string>& sets) {
  const Scene scene = app::load_scene(scene_source(path, toml, name, sets, py::none(), py::none()));
  return reports::theory_json(analysis::theory_for(scene)).dump();
}

// Claims a sweep's folder for the whole sweep (locked until release()).
class SweepFolder {
 public:
  SweepFolder(const std::string& dir, const std::string& scene_path, bool replace)
      : dir_(dir), folder_(app::claim_output_folder(dir, claim_options(scene_path, replace))) {}
  void release() { folder_.release(); }
  void abandon() { folder_.abandon(); }

 private:
  std::string dir_;
  app::OutputFolder folder_;
};

// sweep.csv, the sweep report and sweep.json (last) of points already written into dir:
// points are (values [(key, value)], directory relative to dir, summary.json text).
void write_sweep(const std::string& dir, const std::string& scene_path,
                 const std::vector<std::vector<std::string>>& vary,
                 const std::vector<std::tuple<std::vector<std::pair<std::string, std::string>>,
                                              std::string, std::string>>& points) {
  analysis::Sweep sweep;
  sweep.version = ::roughgas::version();
  sweep.scene_path = scene_path;
  sweep.vary = vary;
  for (const auto& [values, directory, summary] : points) {
    analysis::SweepPoint p;
    p.values = values;
    p.directory = directory;
    p.summary = reports::summary_from_json(nlohmann::json::parse(summary));
    sweep.points.push_back(std::move(p));
  }
  reports::write_sweep_outputs(dir, sweep);
}

// Checks summary.json's text as the report reader does (ValueError naming the key).
void check_summary(const std::string& text, const std::string& file) {
  try {
    (void)reports::summary_from_json(nlohmann::json::parse(text));
  } catch (const std::exception& e) {
    throw InputError(file + ": " + e.what());
  }
}

// `KEY=VALUE` as the call's set={...} names it: set["KEY"] = VALUE.
std::string set_item(const std::string& text) {
  const auto eq = text.find('=');
  if (eq == std::string::npos) return "set[\"" + text + "\"]";
  return "set[\"" + text.substr(0, eq) + "\"] = " + text.substr(eq + 1);
}

// A message of the scene parser in Python terms: the `--set KEY=VALUE` it quotes (at the start,
// in "(from --set ...)" at the end, in "e.g. --set ...") becomes set["KEY"] = VALUE.
std::string python_terms(std::string m) {
  if (m.rfind("--set ", 0) == 0) {
    const auto colon = m.find(": ", 6);
    m = set_item(m.substr(6, colon == std::string::npos ? std::string::npos : colon - 6)) +
        (colon == std::string::npos ? "" : m.substr(colon));
  }
  const std::string from = "(from --set ";
  if (const auto f = m.rfind(from); f != std::string::npos && m.back() == ')')
    m = m.substr(0, f) + "(from " +
        set_item(m.substr(f + from.size(), m.size() - 1 - f - from.size())) + ")";
  const std::string eg = "e.g. --set ";
  if (const auto e = m.find(eg); e != std::string::npos) {
    const auto end = m.find_first_of(" ,;)", e + eg.size());
    const auto n = end == std::string::npos ? std::string::npos : end - e - eg.size();
    m = m.substr(0, e) + "e.g. " + set_item(m.substr(e + eg.size(), n)) +
        (end == std::string::npos ? "" : m.substr(end));
  }
  return m;
}

}  // namespace

PYBIND11_MODULE(_core, m) {
  m.doc() = "roughgas compiled core (use the roughgas package, not this module)";
  m.attr("version") = ::roughgas::version();
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const InputError& e) {
      PyErr_SetString(PyExc_ValueError, python_terms(e.what()).c_str());
    } catch (const reports::MalformedResult& e) {
      PyErr_SetString(PyExc_ValueError, e.what());
    } catch (const Stopped&) {
      PyErr_SetNone(PyExc_KeyboardInterrupt);
    }
  });
  m.def("run", &run_scene, py::arg("path"), py::arg("toml"), py::arg("name"), py::arg("sets"),
        py::arg("replicas"), py::arg("seed"), py::arg("threads"), py::arg("out"),
        py::arg("replace"));
  m.def("resolve", &resolve, py::arg("path"), py::arg("toml"), py::arg("name"), py::arg("sets"),
        py::arg("replicas"), py::arg("seed"));
  m.def("theory", &theory_of, py::arg("path"), py::arg("toml"), py::arg("name"), py::arg("sets"));
  m.def("write_sweep", &write_sweep, py::arg("dir"), py::arg("scene_path"), py::arg("vary"),
        py::arg("points"));
  m.def("point_directories", &app::point_directories, py::arg("points"));
  m.def("check_summary", &check_summary, py::arg("text"), py::arg("file"));
  py::class_<SweepFolder>(m, "SweepFolder")
      .def(py::init<const std::string&, const std::string&, bool>(), py::arg("dir"),
           py::arg("scene_path"), py::arg("replace"))
      .def("release", &SweepFolder::release)
      .def("abandon", &SweepFolder::abandon);
}
