// summary.json, sweep.json and the `roughgas theory` output: the typed analysis::Summary /
// Sweep / Theory written out and read back. Every key of these files is spelled here and
// nowhere else (docs/contracts.md).
#include "reports/summary_json.hpp"

#include <cmath>
#include <stdexcept>

#include "analysis/summarize.hpp"
#include "scene/input_error.hpp"
#include "scene/json.hpp"

namespace roughgas::reports {

using nlohmann::json;

namespace {

// ---- reading: every access names its dotted key when it fails ----------------------------

std::string type_name(const json& j) {
  return j.is_null() ? "null" : j.type_name();
}

// One value of the file and the dotted key that leads to it.
class In {
 public:
  In(const json& j, std::string what, std::string path = "")
      : j_(&j), what_(std::move(what)), path_(std::move(path)) {}

  // Present, even as null (a non-finite number).
  bool has(const std::string& key) const { return j_->is_object() && j_->contains(key); }
  // Present and not null.
  bool has_value(const std::string& key) const { return has(key) && !(*j_)[key].is_null(); }
  In at(const std::string& key) const {
    if (!j_->is_object()) fail("expected an object, got " + type_name(*j_));
    const auto it = j_->find(key);
    if (it == j_->end()) {
      throw std::runtime_error(what_ + ": missing key " + join(key));
    }
    return In(*it, what_, join(key));
  }
  In at(std::size_t i) const {
    if (!j_->is_array()) fail("expected an array, got " + type_name(*j_));
    if (i >= j_->size()) fail("expected at least " + std::to_string(i + 1) + " elements");
    return In((*j_)[i], what_, path_ + "[" + std::to_string(i) + "]");
  }
  std::size_t size() const {
    if (!j_->is_array()) fail("expected an array, got " + type_name(*j_));
    return j_->size();
  }
  const json& raw() const { return *j_; }
  const std::string& path() const { return path_; }

  // A JSON number; null (how non-finite numbers are written) reads as NaN.
  double number() const {
    if (j_->is_null()) return NAN;
    if (!j_->is_number()) fail("expected a number, got " + type_name(*j_));
    return j_->get<double>();
  }
  int integer() const {
    if (!j_->is_number_integer()) fail("expected an integer, got " + type_name(*j_));
    return j_->get<int>();
  }
  std::uint64_t unsigned_integer() const {
    const bool ok =
        j_->is_number_unsigned() || (j_->is_number_integer() && j_->get<std::int64_t>() >= 0);
    if (!ok) fail("expected a non-negative integer, got " + type_name(*j_));
    return j_->get<std::uint64_t>();
  }
  bool boolean() const {
    if (!j_->is_boolean()) fail("expected true or false, got " + type_name(*j_));
    return j_->get<bool>();
  }
  std::string string() const {
    if (!j_->is_string()) fail("expected a string, got " + type_name(*j_));
    return j_->get<std::string>();
  }
  [[noreturn]] void fail(const std::string& message) const {
    throw std::runtime_error(what_ + ": key " + (path_.empty() ? "(top level)" : path_) + ": " +
                             message);
  }

 private:
  std::string join(const std::string& key) const { return path_.empty() ? key : path_ + "." + key; }
  const json* j_;
  std::string what_, path_;
};

analysis::Interval interval_from(const In& in) {
  if (in.size() != 2) in.fail("expected [lo, hi]");
  return {in.at(0).number(), in.at(1).number()};
}

analysis::Observable observable_from(const In& in) {
  analysis::Observable o;
  o.value = in.at("value").number();
  if (in.has("error")) o.error = in.at("error").number();
  o.text = in.at("text").string();
  o.method = in.at("method").string();
  if (in.has("interval_68")) {
    analysis::BootstrapRecord b;
    b.interval_68 = interval_from(in.at("interval_68"));
    b.interval_68_kind = in.at("interval_68_kind").string();
    b.interval_95 = interval_from(in.at("interval_95"));
    b.percentile_68 = interval_from(in.at("percentile_68"));
    b.basic_68 = interval_from(in.at("basic_68"));
    b.bias = in.at("bootstrap_bias").number();
    b.resamples = in.at("resamples").integer();
    b.resamples_failed = in.at("resamples_failed").integer();
    o.bootstrap = b;
  }
  if (in.has("systematic_fit_range"))
    o.systematic_fit_range = in.at("systematic_fit_range").number();
  if (in.has("alpha_from_kurtosis")) o.alpha_from_kurtosis = in.at("alpha_from_kurtosis").number();
  if (in.has("shape_error")) {
    const In e = in.at("shape_error");
    analysis::ShapeErrorRecord r;
    r.units = e.at("units").integer();
    r.replicas = e.at("replicas").integer();
    r.se_units = e.at("se_units").number();
    if (e.has("se_replicas")) r.se_replicas = e.at("se_replicas").number();
    o.shape_error = r;
  }
  if (in.has("text_with_systematic"))
    o.text_with_systematic = in.at("text_with_systematic").string();
  return o;
}

analysis::DistributionFits fits_from(const In& in) {
  analysis::DistributionFits d;
  const In f = in.at("default");
  auto& r = d.fit;
  r.method = f.at("method").string();
  r.message = f.at("message").string();
  r.alpha = f.at("alpha").number();
  r.alpha_hessian_error = f.at("alpha_hessian_error").number();
  r.sigma = f.at("sigma").number();
  r.A = f.at("A").number();
  r.B = f.at("B").number();
  r.chi2_lambda = f.at("chi2_lambda").number();
  r.events = f.at("events").number();
  r.ndf = f.at("ndf").integer();
  r.converged = f.at("converged").boolean();
  r.range = interval_from(f.at("range"));
  if (f.has("p_value_toys")) r.p_value_toys = f.at("p_value_toys").number();
  if (f.has("toys")) r.toys = f.at("toys").integer();
  if (in.has("alpha_vs_range")) {
    const In pts = in.at("alpha_vs_range");
    for (std::size_t i = 0; i < pts.size(); ++i) {
      const In p = pts.at(i);
      d.alpha_vs_range.push_back({p.at("x_max").number(), p.at("alpha").number(),
                                  p.at("alpha_error").number(), p.at("converged").boolean()});
    }
  }
  if (in.has("paper")) {
    const In p = in.at("paper");
    analysis::PaperFitRecord pf;
    pf.A = p.at("A").number();
    pf.B = p.at("B").number();
    pf.alpha = p.at("alpha").number();
    pf.chi2 = p.at("chi2").number();
    pf.ndf = p.at("ndf").integer();
    pf.converged = p.at("converged").boolean();
    pf.method = p.at("method").string();
    d.paper = pf;
  }
  return d;
}

analysis::Cost cost_from(const In& in) {
  analysis::Cost c{in.at("wall_s").number(), in.at("cpu_s").number(),
                   in.at("collisions").unsigned_integer()};
  // Absent in a summary.json of an older version.
  if (in.has_value("simulate_s")) c.simulate_s = in.at("simulate_s").number();
  if (in.has_value("analyse_s")) c.analyse_s = in.at("analyse_s").number();
  if (in.has_value("report_s")) c.report_s = in.at("report_s").number();
  return c;
}

std::map<std::string, analysis::Observable> observables_from(const In& in) {
  std::map<std::string, analysis::Observable> out;
  if (!in.raw().is_object()) in.fail("expected an object, got " + type_name(in.raw()));
  for (const auto& [k, v] : in.raw().items()) out.emplace(k, observable_from(in.at(k)));
  return out;
}

// Version, replicas, seed, cost and observables: all that a cost.json level holds.
void numbers_from(const In& in, analysis::Summary& s) {
  s.version = in.at("version").string();
  s.replicas = in.at("replicas").integer();
  s.seed = in.at("seed").unsigned_integer();
  s.cost = cost_from(in.at("cost"));
  s.observables = observables_from(in.at("observables"));
}

// "structure": {"reference": {name: number}, "curves": {name: {x, y, method, points: [[x, y,
// error]...], theory, theory_label}}}.
analysis::StructureSummary structure_from(const In& in) {
  analysis::StructureSummary st;
  const In ref = in.at("reference");
  if (!ref.raw().is_object()) ref.fail("expected an object, got " + type_name(ref.raw()));
  for (const auto& [k, v] : ref.raw().items())
    if (!st.reference.set(k, ref.at(k).number())) ref.at(k).fail("unknown reference value");
  const In curves = in.at("curves");
  if (!curves.raw().is_object()) curves.fail("expected an object, got " + type_name(curves.raw()));
  for (const auto& [k, v] : curves.raw().items()) {
    const In c = curves.at(k);
    analysis::Curve cv;
    cv.x = c.at("x").string();
    cv.y = c.at("y").string();
    cv.method = c.at("method").string();
    const In pts = c.at("points");
    for (std::size_t i = 0; i < pts.size(); ++i) {
      const In p = pts.at(i);
      if (p.size() != 3) p.fail("expected [x, y, error]");
      cv.points.push_back({p.at(0).number(), p.at(1).number(), p.at(2).number()});
    }
    if (c.has("theory")) {
      const In t = c.at("theory");
      if (t.size() != cv.points.size()) t.fail("expected one value per point");
      for (std::size_t i = 0; i < t.size(); ++i) cv.theory.push_back(t.at(i).number());
      cv.theory_label = c.at("theory_label").string();
    }
    st.curves.emplace(k, std::move(cv));
  }
  return st;
}

// "kick_cycle": {"f_dr", "collision_rate", "method", "bins": [{"phase": [lo, hi], "snapshots",
// "T_tr", "T_rot", "K_omega"}]} (observables as in "observables").
analysis::KickCycle kick_cycle_from(const In& in) {
  analysis::KickCycle kc;
  kc.f_dr = in.at("f_dr").number();
  kc.collision_rate = in.at("collision_rate").number();
  kc.method = in.at("method").string();
  const In bins = in.at("bins");
  for (std::size_t i = 0; i < bins.size(); ++i) {
    const In b = bins.at(i);
    analysis::KickCycleBin out;
    out.phase = interval_from(b.at("phase"));
    out.snapshots = b.at("snapshots").unsigned_integer();
    out.T_tr = observable_from(b.at("T_tr"));
    out.T_rot = observable_from(b.at("T_rot"));
    out.K_omega = observable_from(b.at("K_omega"));
    kc.bins.push_back(std::move(out));
  }
  return kc;
}

analysis::Summary summary_from(const In& in) {
  analysis::Summary s;
  if (in.has("schema_version")) {
    const int v = in.at("schema_version").integer();
    if (v > analysis::kSchemaVersion)
      in.at("schema_version")
          .fail("version " + std::to_string(v) + " is newer than this roughgas reads (" +
                std::to_string(analysis::kSchemaVersion) + ")");
  }
  numbers_from(in, s);
  try {
    s.scene = scene_from_json(in.at("scene").raw());
  } catch (const InputError& e) {
    in.at("scene").fail(e.what());
  }
  if (in.has("replica_range")) {
    const In r = in.at("replica_range");
    if (r.size() != 2) r.fail("expected [first, last]");
    s.replica_range = std::pair{r.at(0).integer(), r.at(1).integer()};
  }
  const In st = in.at("steady_state");
  s.steady_state.reached = st.at("reached").boolean();
  // Before schema 2's verdict key a summary had two outcomes only.
  s.steady_state.verdict = st.has("verdict")        ? st.at("verdict").string()
                           : s.steady_state.reached ? "reached"
                                                    : "not reached";
  s.steady_state.detail = st.at("detail").string();
  if (in.has("fits")) {
    const In f = in.at("fits");
    if (!f.raw().is_object()) f.fail("expected an object, got " + type_name(f.raw()));
    for (const auto& [k, v] : f.raw().items()) s.fits.emplace(k, fits_from(f.at(k)));
  }
  if (in.has("replica_failures")) {
    const In rf = in.at("replica_failures");
    for (std::size_t i = 0; i < rf.size(); ++i)
      s.replica_failures.push_back(
          {rf.at(i).at("replica").integer(), rf.at(i).at("status").string()});
  }
  if (in.has_value("initial")) {  // merge of old shards wrote null
    const In i = in.at("initial");
    s.initial = analysis::InitialState{i.at("T_tr").number(), i.at("T_rot").number(),
                                       i.at("from").string()};
    // The scene the summary was made from started there (the resolved start).
    s.scene.model.T_tr0 = s.initial->T_tr;
    s.scene.model.T_rot0 = s.initial->T_rot;
  }
  if (in.has_value("analysis")) {
    const In a = in.at("analysis");
    analysis::AnalysisRecord r;
    r.bootstrap_resamples = a.at("bootstrap_resamples").integer();
    r.toys = a.at("toys").integer();
    if (a.has_value("fit_window"))
      r.fit_window = std::pair{a.at("fit_window").at(std::size_t{0}).number(),
                               a.at("fit_window").at(std::size_t{1}).number()};
    if (a.has_value("fit_method"))
      r.fit_method = analysis::fit_method_from_name(a.at("fit_method").string())
                         .value_or(analysis::FitMethod::likelihood);
    s.analysis = r;
  }
  if (in.has_value("structure")) s.structure = structure_from(in.at("structure"));
  if (in.has_value("kick_cycle")) s.kick_cycle = kick_cycle_from(in.at("kick_cycle"));
  if (in.has_value("target")) {  // a run that grew toward run.target
    const In t = in.at("target");
    analysis::TargetOutcome o;
    o.stopped_by = t.at("stopped_by").string();
    o.predicted_replicas = t.at("predicted_replicas").integer();
    o.predicted_cpu_s = t.at("predicted_cpu_s").number();
    for (std::size_t i = 0; i < t.at("batches").size(); ++i)
      o.batches.push_back(t.at("batches").at(i).integer());
    const In items = t.at("targets");
    for (std::size_t i = 0; i < items.size(); ++i) {
      const In x = items.at(i);
      analysis::TargetOutcome::Item item{x.at("key").string(), x.at("wanted_text").string(),
                                         x.at("wanted").number(), std::nullopt,
                                         x.at("met").boolean()};
      if (x.has_value("error")) item.error = x.at("error").number();
      o.targets.push_back(item);
    }
    s.target = o;
  }
  s.theory = analysis::theory_for(s.scene);
  return s;
}

// ---- writing ------------------------------------------------------------------------------

json interval_json(const analysis::Interval& i) {
  return json::array({i.lo, i.hi});
}

json observable_json(const analysis::Observable& o) {
  json j;
  j["value"] = o.value;
  if (o.error) j["error"] = *o.error;
  j["text"] = o.text;
  j["method"] = o.method;
  if (o.bootstrap) {
    const auto& b = *o.bootstrap;
    j["interval_68"] = interval_json(b.interval_68);
    j["interval_68_kind"] = b.interval_68_kind;
    j["interval_95"] = interval_json(b.interval_95);
    j["percentile_68"] = interval_json(b.percentile_68);
    j["basic_68"] = interval_json(b.basic_68);
    j["bootstrap_bias"] = b.bias;
    j["resamples"] = b.resamples;
    j["resamples_failed"] = b.resamples_failed;
  }
  if (o.systematic_fit_range) j["systematic_fit_range"] = *o.systematic_fit_range;
  if (o.alpha_from_kurtosis) j["alpha_from_kurtosis"] = *o.alpha_from_kurtosis;
  if (o.shape_error) {
    const auto& e = *o.shape_error;
    json je = {{"units", e.units}, {"replicas", e.replicas}, {"se_units", e.se_units}};
    if (e.se_replicas) je["se_replicas"] = *e.se_replicas;
    j["shape_error"] = je;
  }
  if (o.text_with_systematic) j["text_with_systematic"] = *o.text_with_systematic;
  return j;
}

json fits_json(const analysis::DistributionFits& d) {
  const auto& f = d.fit;
  json j;
  j["default"] = {{"method", f.method},
                  {"alpha", f.alpha},
                  {"alpha_hessian_error", f.alpha_hessian_error},
                  {"sigma", f.sigma},
                  {"A", f.A},
                  {"B", f.B},
                  {"chi2_lambda", f.chi2_lambda},
                  {"ndf", f.ndf},
                  {"converged", f.converged},
                  {"message", f.message},
                  {"events", f.events},
                  {"range", interval_json(f.range)}};
  if (f.p_value_toys) j["default"]["p_value_toys"] = *f.p_value_toys;
  if (f.toys) j["default"]["toys"] = *f.toys;
  if (!d.alpha_vs_range.empty()) {
    json pts = json::array();
    for (const auto& p : d.alpha_vs_range)
      pts.push_back({{"x_max", p.x_max},
                     {"alpha", p.alpha},
                     {"alpha_error", p.alpha_error},
                     {"converged", p.converged}});
    j["alpha_vs_range"] = pts;
  }
  if (d.paper) {
    const auto& p = *d.paper;
    j["paper"] = {{"A", p.A},          {"B", p.B},     {"alpha", p.alpha},
                  {"chi2", p.chi2},    {"ndf", p.ndf}, {"converged", p.converged},
                  {"method", p.method}};
  }
  return j;
}

json steady_json(const theory::SteadyState& s) {
  if (!s.exists) return {{"exists", false}, {"reason", s.reason}};
  return {{"exists", true},
          {"T_tr", s.T_tr},
          {"T_rot", s.T_rot},
          {"R", s.R},
          {"collision_rate", s.collision_rate}};
}

json cooling_json(const theory::Cooling& c) {
  if (!c.exists) return {{"exists", false}, {"reason", c.reason}};
  json j = {{"exists", true}, {"tau", c.tau}, {"T_tr0", c.T_tr0}};
  // R_HCS has no finite value when rotation decouples; the contract says: absent, not NaN.
  if (c.R) j["R"] = *c.R;
  if (!c.note.empty()) j["note"] = c.note;
  return j;
}

}  // namespace

json replica_failures_json(const std::vector<analysis::ReplicaFailure>& failures) {
  json j = json::array();
  for (const auto& f : failures) j.push_back({{"replica", f.replica}, {"status", f.status}});
  return j;
}

json to_json(const analysis::Summary& s) {
  json j;
  j["schema_version"] = analysis::kSchemaVersion;
  j["version"] = s.version;
  j["scene"] = scene_to_json(s.scene);
  j["replicas"] = s.replicas;
  if (s.replica_range) j["replica_range"] = {s.replica_range->first, s.replica_range->second};
  j["seed"] = s.seed;
  const auto& c = s.cost;
  const double sim_s = c.simulate_s > 0 ? c.simulate_s : c.wall_s;  // the ensemble's wall time
  j["cost"] = {{"wall_s", c.wall_s},
               {"simulate_s", c.simulate_s},
               {"analyse_s", c.analyse_s},
               {"report_s", c.report_s},
               {"cpu_s", c.cpu_s},
               {"collisions", c.collisions},
               {"collisions_per_s", sim_s > 0 ? c.collisions / sim_s : 0.0},
               {"collisions_per_cpu_s", c.cpu_s > 0 ? c.collisions / c.cpu_s : 0.0}};
  j["replica_failures"] = replica_failures_json(s.replica_failures);
  j["theory"] = theory_summary_json(s.theory);
  j["observables"] = json::object();
  for (const auto& [k, o] : s.observables) j["observables"][k] = observable_json(o);
  j["steady_state"] = {{"reached", s.steady_state.reached},
                       {"verdict", s.steady_state.verdict},
                       {"detail", s.steady_state.detail}};
  for (const auto& [k, f] : s.fits) j["fits"][k] = fits_json(f);
  if (s.initial)
    j["initial"] = {
        {"T_tr", s.initial->T_tr}, {"T_rot", s.initial->T_rot}, {"from", s.initial->from}};
  if (s.analysis) {
    j["analysis"] = {{"bootstrap_resamples", s.analysis->bootstrap_resamples},
                     {"toys", s.analysis->toys}};
    if (s.analysis->fit_window)
      j["analysis"]["fit_window"] = {s.analysis->fit_window->first, s.analysis->fit_window->second};
    if (s.analysis->fit_method != analysis::FitMethod::likelihood)
      j["analysis"]["fit_method"] = analysis::fit_method_name(s.analysis->fit_method);
  }
  if (s.structure) {
    json st{{"reference", json::object()}, {"curves", json::object()}};
    s.structure->reference.for_each(
        [&](std::string_view k, double v) { st["reference"][std::string(k)] = v; });
    for (const auto& [k, c] : s.structure->curves) {
      json cj{{"x", c.x}, {"y", c.y}, {"method", c.method}, {"points", json::array()}};
      for (const auto& p : c.points) cj["points"].push_back({p.x, p.y, p.error});
      if (!c.theory.empty()) {
        cj["theory"] = c.theory;
        cj["theory_label"] = c.theory_label;
      }
      st["curves"][k] = std::move(cj);
    }
    j["structure"] = std::move(st);
  }
  if (s.kick_cycle) {
    json bins = json::array();
    for (const auto& b : s.kick_cycle->bins)
      bins.push_back({{"phase", interval_json(b.phase)},
                      {"snapshots", b.snapshots},
                      {"T_tr", observable_json(b.T_tr)},
                      {"T_rot", observable_json(b.T_rot)},
                      {"K_omega", observable_json(b.K_omega)}});
    j["kick_cycle"] = {{"f_dr", s.kick_cycle->f_dr},
                       {"collision_rate", s.kick_cycle->collision_rate},
                       {"method", s.kick_cycle->method},
                       {"bins", bins}};
  }
  if (s.target) {
    json items = json::array();
    for (const auto& t : s.target->targets) {
      json x = {
          {"key", t.key}, {"wanted_text", t.wanted_text}, {"wanted", t.wanted}, {"met", t.met}};
      x["error"] = t.error ? json(*t.error) : json(nullptr);
      items.push_back(x);
    }
    j["target"] = {{"targets", items},
                   {"batches", s.target->batches},
                   {"stopped_by", s.target->stopped_by},
                   {"predicted_replicas", s.target->predicted_replicas},
                   {"predicted_cpu_s", s.target->predicted_cpu_s}};
  }
  return j;
}

analysis::Summary summary_from_json(const json& j) {
  return summary_from(In(j, "summary"));
}

analysis::Summary summary_numbers_from_json(const json& j) {
  analysis::Summary s;
  numbers_from(In(j, "summary numbers"), s);
  return s;
}

json to_json(const analysis::Sweep& sw) {
  json j;
  j["version"] = sw.version;
  j["scene"] = sw.scene_path;
  j["vary"] = json::array();
  for (const auto& axis : sw.vary) j["vary"].push_back(axis);
  j["points"] = json::array();
  for (const auto& p : sw.points) {
    json pj = to_json(p.summary);
    pj["point"] = json::object();
    for (const auto& [k, v] : p.values) pj["point"][k] = v;
    pj["directory"] = p.directory;
    j["points"].push_back(std::move(pj));
  }
  return j;
}

analysis::Sweep sweep_from_json(const json& j) {
  const In in(j, "sweep");
  analysis::Sweep sw;
  sw.version = in.at("version").string();
  sw.scene_path = in.at("scene").string();
  const In vary = in.at("vary");
  for (std::size_t a = 0; a < vary.size(); ++a) {
    std::vector<std::string> keys;
    for (std::size_t k = 0; k < vary.at(a).size(); ++k) keys.push_back(vary.at(a).at(k).string());
    sw.vary.push_back(std::move(keys));
  }
  const In points = in.at("points");
  for (std::size_t i = 0; i < points.size(); ++i) {
    const In p = points.at(i);
    analysis::SweepPoint sp;
    sp.summary = summary_from(In(p.raw(), "sweep point " + std::to_string(i)));
    const In values = p.at("point");
    if (!values.raw().is_object())
      values.fail("expected an object, got " + type_name(values.raw()));
    for (const auto& [k, v] : values.raw().items())
      sp.values.emplace_back(k, values.at(k).string());
    sp.directory = p.at("directory").string();
    sw.points.push_back(std::move(sp));
  }
  return sw;
}

json theory_json(const analysis::Theory& t) {
  const auto& c = t.prediction.c;
  json j;
  j["coefficients"] = {{"eta", c.eta}, {"A", c.A}, {"B", c.B},
                       {"C", c.C},     {"G", c.G}, {"Gamma", c.Gamma}};
  j["steady_state"] = steady_json(t.prediction.steady);
  j["cooling"] = cooling_json(t.prediction.cooling);
  if (!t.note.empty()) j["note"] = t.note;
  return j;
}

json theory_summary_json(const analysis::Theory& t) {
  return t.driven ? steady_json(t.prediction.steady) : cooling_json(t.prediction.cooling);
}

}  // namespace roughgas::reports
