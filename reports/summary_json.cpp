// summary.json, sweep.json and the `roughgas theory` output: the typed analysis::Summary /
// Sweep / Theory written out and read back by one field table per struct (json_fields.hpp
// walks each table both ways). Every key of these files is spelled here, once, and nowhere
// else (docs/contracts.md).
#include "reports/summary_json.hpp"

#include <cmath>

#include "analysis/cost_study.hpp"
#include "analysis/paper_record.hpp"
#include "analysis/summarize.hpp"
#include "reports/json_fields.hpp"
#include "scene/json.hpp"

namespace roughgas::reports {

namespace json_fields {

using namespace analysis;

// ---- values that are not plain numbers, strings or tables ---------------------------------

template <>
struct Codec<Scene> {  // validated like a scene file; its errors name the scene key
  static json write(const Scene& s) { return scene_to_json(s); }
  static Scene read(const In& in) {
    try {
      return scene_from_json(in.raw());
    } catch (const std::exception& e) {  // InputError names the key; anything else too
      in.fail(e.what());
    }
  }
};

template <>
struct Codec<FitMethod> {
  static json write(FitMethod m) { return fit_method_name(m); }
  static FitMethod read(const In& in) {
    if (const auto m = fit_method_from_name(in.string())) return *m;
    in.fail(std::string("expected \"") + fit_method_name(FitMethod::likelihood) + "\" or \"" +
            fit_method_name(FitMethod::least_squares) + "\"");
  }
};

template <>
struct Codec<stats::Verdict> {
  static json write(stats::Verdict v) { return stats::verdict_text(v); }
  static stats::Verdict read(const In& in) {
    if (const auto v = stats::verdict_from_text(in.string())) return *v;
    in.fail(std::string("expected one of \"") + stats::verdict_text(stats::Verdict::reached) +
            "\", \"" + stats::verdict_text(stats::Verdict::equilibrium) + "\", \"" +
            stats::verdict_text(stats::Verdict::inconclusive) + "\", \"" +
            stats::verdict_text(stats::Verdict::not_reached) + "\"");
  }
};

template <>
struct ArrayTable<Interval> {
  static auto elements() {
    return std::tuple{element("lo", &Interval::lo), element("hi", &Interval::hi)};
  }
};

template <>
struct ArrayTable<CurvePoint> {
  static auto elements() {
    return std::tuple{element("x", &CurvePoint::x), element("y", &CurvePoint::y),
                      element("error", &CurvePoint::error)};
  }
};

// ---- summary.json -------------------------------------------------------------------------

// Written into the observable's own object; present when interval_68 is.
template <>
struct Table<BootstrapRecord> {
  static auto fields() {
    using B = BootstrapRecord;
    return std::tuple{
        field("interval_68", &B::interval_68), field("interval_68_kind", &B::interval_68_kind),
        field("interval_95", &B::interval_95), field("percentile_68", &B::percentile_68),
        field("basic_68", &B::basic_68),       field("bootstrap_bias", &B::bias),
        field("resamples", &B::resamples),     field("resamples_failed", &B::resamples_failed)};
  }
};

template <>
struct Table<ShapeErrorRecord> {
  static auto fields() {
    using E = ShapeErrorRecord;
    return std::tuple{field("units", &E::units), field("replicas", &E::replicas),
                      field("se_units", &E::se_units), field("se_replicas", &E::se_replicas)};
  }
};

template <>
struct Table<Observable> {
  static auto fields() {
    using O = Observable;
    return std::tuple{field("value", &O::value),
                      field("error", &O::error),
                      field("text", &O::text),
                      field("method", &O::method),
                      field("bootstrap", &O::bootstrap).flattened(),
                      field("systematic_fit_range", &O::systematic_fit_range),
                      field("alpha_from_kurtosis", &O::alpha_from_kurtosis),
                      field("shape_error", &O::shape_error),
                      field("text_with_systematic", &O::text_with_systematic)};
  }
};

template <>
struct Table<FitRecord> {
  static auto fields() {
    using F = FitRecord;
    return std::tuple{field("method", &F::method),
                      field("message", &F::message),
                      field("alpha", &F::alpha),
                      field("alpha_hessian_error", &F::alpha_hessian_error),
                      field("sigma", &F::sigma),
                      field("A", &F::A),
                      field("B", &F::B),
                      field("chi2_lambda", &F::chi2_lambda),
                      field("events", &F::events),
                      field("ndf", &F::ndf),
                      field("converged", &F::converged),
                      field("range", &F::range),
                      field("p_value_toys", &F::p_value_toys),
                      field("toys", &F::toys),
                      field("toys_dispersion", &F::toys_dispersion)};
  }
};

template <>
struct Table<RangePoint> {
  static auto fields() {
    using P = RangePoint;
    return std::tuple{field("x_max", &P::x_max), field("alpha", &P::alpha),
                      field("alpha_error", &P::alpha_error), field("converged", &P::converged)};
  }
};

template <>
struct Table<PaperFitRecord> {
  static auto fields() {
    using P = PaperFitRecord;
    return std::tuple{field("A", &P::A),          field("B", &P::B),
                      field("alpha", &P::alpha),  field("chi2", &P::chi2),
                      field("ndf", &P::ndf),      field("converged", &P::converged),
                      field("method", &P::method)};
  }
};

template <>
struct Table<DistributionFits> {
  static auto fields() {
    using D = DistributionFits;
    return std::tuple{field("default", &D::fit),
                      field("alpha_vs_range", &D::alpha_vs_range).omitted_when_empty(),
                      field("paper", &D::paper)};
  }
};

template <>
struct Table<SteadyStateVerdict> {
  static auto fields() {
    using V = SteadyStateVerdict;
    return std::tuple{
        // Derived from the verdict; a file from before schema 2 has only this: two outcomes.
        custom<V>(
            "reached", [](const V& v) -> std::optional<json> { return v.reached(); },
            [](const In& in, const char* key, V& v) {
              v.verdict =
                  in.at(key).boolean() ? stats::Verdict::reached : stats::Verdict::not_reached;
            }),
        field("verdict", &V::verdict).optional_on_read(), field("detail", &V::detail)};
  }
};

template <>
struct Table<ReplicaFailure> {
  static auto fields() {
    return std::tuple{field("replica", &ReplicaFailure::replica),
                      field("status", &ReplicaFailure::status)};
  }
};

template <>
struct Table<Cost> {
  static auto fields() {
    using C = Cost;
    return std::tuple{field("wall_s", &C::wall_s),
                      // Absent in a summary.json of an older version.
                      field("simulate_s", &C::simulate_s).optional_on_read(),
                      field("prepare_s", &C::prepare_s).omitted_when_empty(),
                      field("analyse_s", &C::analyse_s).optional_on_read(),
                      field("report_s", &C::report_s).optional_on_read(), field("cpu_s", &C::cpu_s),
                      field("collisions", &C::collisions),
                      // Rates, derived: per second of the ensemble's wall time, and per CPU second.
                      custom<C>("collisions_per_s",
                                [](const C& c) -> std::optional<json> {
                                  const double sim_s = c.simulate_s > 0 ? c.simulate_s : c.wall_s;
                                  return sim_s > 0 ? c.collisions / sim_s : 0.0;
                                }),
                      custom<C>("collisions_per_cpu_s", [](const C& c) -> std::optional<json> {
                        return c.cpu_s > 0 ? c.collisions / c.cpu_s : 0.0;
                      })};
  }
};

// The resolved start, which becomes the scene's (after_read): a temperature.
void check_temperature(const In& in, double T) {
  if (!(T > 0) || !std::isfinite(T)) in.fail("expected a finite positive temperature");
}

template <>
struct Table<InitialState> {
  static auto fields() {
    using I = InitialState;
    return std::tuple{field("T_tr", &I::T_tr).checked([](const In& in, const I& i) {
                        check_temperature(in, i.T_tr);
                      }),
                      field("T_rot", &I::T_rot).checked([](const In& in, const I& i) {
                        check_temperature(in, i.T_rot);
                      }),
                      field("from", &I::from)};
  }
};

template <>
struct Table<AnalysisRecord> {
  static auto fields() {
    using A = AnalysisRecord;
    return std::tuple{field("bootstrap_resamples", &A::bootstrap_resamples),
                      field("toys", &A::toys), field("fit_window", &A::fit_window),
                      // Recorded only for the least-squares re-fit.
                      field("fit_method", &A::fit_method).omitted_when_empty()};
  }
};

template <>
struct Table<Curve> {
  static auto fields() {
    using C = Curve;
    return std::tuple{
        field("x", &C::x),
        field("y", &C::y),
        field("method", &C::method),
        field("points", &C::points),
        field("theory", &C::theory).omitted_when_empty().checked([](const In& in, const C& c) {
          if (c.theory.size() != c.points.size()) in.fail("expected one value per point");
        }),
        field("theory_label", &C::theory_label).only_when([](const C& c) {
          return !c.theory.empty();
        })};
  }
};

// The theory values beside the structure curves: the names are StructureReference's own list
// (kFields), so they are spelled once; an unknown name is refused.
template <>
struct Codec<StructureReference> {
  static json write(const StructureReference& r) {
    json j = json::object();
    r.for_each([&](std::string_view k, double v) { j[std::string(k)] = Codec<double>::write(v); });
    return j;
  }
  static StructureReference read(const In& in) {
    in.require_object();
    StructureReference r;
    for (const auto& [k, v] : in.raw().items())
      if (!r.set(k, Codec<double>::read(in.at(k)))) in.at(k).fail("unknown reference value");
    return r;
  }
};

template <>
struct Table<StructureSummary> {
  static auto fields() {
    return std::tuple{field("reference", &StructureSummary::reference),
                      field("curves", &StructureSummary::curves)};
  }
};

template <>
struct Table<KickCycleBin> {
  static auto fields() {
    using B = KickCycleBin;
    return std::tuple{field("phase", &B::phase), field("snapshots", &B::snapshots),
                      field("T_tr", &B::T_tr), field("T_rot", &B::T_rot),
                      field("K_omega", &B::K_omega)};
  }
};

template <>
struct Table<KickCycle> {
  static auto fields() {
    using K = KickCycle;
    return std::tuple{field("f_dr", &K::f_dr), field("collision_rate", &K::collision_rate),
                      field("method", &K::method), field("bins", &K::bins)};
  }
};

template <>
struct Table<TargetOutcome::Item> {
  static auto fields() {
    using I = TargetOutcome::Item;
    return std::tuple{field("key", &I::key), field("wanted_text", &I::wanted_text),
                      field("wanted", &I::wanted), field("error", &I::error).null_if_empty(),
                      field("met", &I::met)};
  }
};

template <>
struct Table<TargetOutcome> {
  static auto fields() {
    using T = TargetOutcome;
    return std::tuple{field("targets", &T::targets), field("batches", &T::batches),
                      field("stopped_by", &T::stopped_by),
                      field("predicted_replicas", &T::predicted_replicas),
                      field("predicted_cpu_s", &T::predicted_cpu_s)};
  }
};

// ---- the `roughgas theory` output ---------------------------------------------------------

template <>
struct Table<theory::Coefficients> {
  static auto fields() {
    using C = theory::Coefficients;
    return std::tuple{field("eta", &C::eta), field("A", &C::A), field("B", &C::B),
                      field("C", &C::C),     field("G", &C::G), field("Gamma", &C::Gamma)};
  }
};

// Without a steady state only the reason why.
template <>
struct Table<theory::SteadyState> {
  static auto fields() {
    using S = theory::SteadyState;
    constexpr auto exists = [](const S& s) { return s.exists; };
    return std::tuple{field("exists", &S::exists),
                      field("reason", &S::reason).only_when([](const S& s) { return !s.exists; }),
                      field("T_tr", &S::T_tr).only_when(exists),
                      field("T_rot", &S::T_rot).only_when(exists),
                      field("R", &S::R).only_when(exists),
                      field("collision_rate", &S::collision_rate).only_when(exists)};
  }
};

template <>
struct Table<theory::Cooling> {
  static auto fields() {
    using C = theory::Cooling;
    constexpr auto exists = [](const C& c) { return c.exists; };
    return std::tuple{
        field("exists", &C::exists),
        field("reason", &C::reason).only_when([](const C& c) { return !c.exists; }),
        field("tau", &C::tau).only_when(exists), field("T_tr0", &C::T_tr0).only_when(exists),
        // R_HCS has no finite value when rotation decouples; the contract says: absent, not NaN.
        field("R", &C::R).only_when(exists),
        field("note", &C::note).only_when(exists).omitted_when_empty()};
  }
};

template <>
struct Table<theory::TheoryPrediction> {
  static auto fields() {
    using P = theory::TheoryPrediction;
    return std::tuple{field("coefficients", &P::c), field("steady_state", &P::steady),
                      field("cooling", &P::cooling)};
  }
};

// `theory` and `driven` are derived from the scene; only the prediction and note are written.
template <>
struct Table<Theory> {
  static auto fields() {
    // The dimension: the coefficients and rates are those of disks (2) or spheres (3).
    return std::tuple{custom<Theory>("dimension",
                                     [](const Theory& t) -> std::optional<json> {
                                       return t.prediction.c.dimension;
                                     }),
                      field("prediction", &Theory::prediction).flattened(),
                      field("note", &Theory::note).omitted_when_empty()};
  }
};

// Free cooling: whether the gas stayed homogeneous, and the evidence per quarter.
template <>
struct Table<HomogeneityQuarter> {
  static auto fields() {
    using Q = HomogeneityQuarter;
    return std::tuple{field("t_begin", &Q::t_begin),
                      field("collisions_per_particle", &Q::collisions_per_particle),
                      field("R", &Q::R), field("haff_slope", &Q::haff_slope),
                      field("S_k_min", &Q::S_k_min)};
  }
};
template <>
struct Table<Homogeneity> {
  static auto fields() {
    using H = Homogeneity;
    return std::tuple{field("verdict", &H::verdict),
                      field("since_t", &H::since_t),
                      field("since_collisions_per_particle", &H::since_collisions_per_particle),
                      field("haff_slope_theory", &H::haff_slope_theory),
                      field("quarters", &H::quarters),
                      field("detail", &H::detail)};
  }
};

// An undriven elastic gas: equilibrium (always exists).
template <>
struct Table<Equilibrium> {
  static auto fields() {
    using E = Equilibrium;
    return std::tuple{custom<E>("exists", [](const E&) -> std::optional<json> { return true; }),
                      field("distribution", &E::distribution),
                      field("T_tr", &E::T_tr),
                      field("T_rot", &E::T_rot),
                      field("R", &E::R),
                      field("collision_rate", &E::collision_rate),
                      field("K", &E::K),
                      field("a2", &E::a2)};
  }
};

// summary.json's `theory`: the steady state of a driven scene, the equilibrium of an undriven
// elastic one, the cooling state otherwise.
json theory_of_summary(const Theory& t) {
  json j = t.equilibrium ? write_object(*t.equilibrium)
           : t.driven    ? write_object(t.prediction.steady)
                         : write_object(t.prediction.cooling);
  // What the theory leaves out for this scene (not said of an equilibrium).
  if (!t.equilibrium && !t.note.empty()) j["note"] = t.note;
  // Spheres say so (2D summaries keep their bytes: no key means disks).
  if (t.prediction.c.dimension == 3) j["dimension"] = 3;
  return j;
}

// ---- summary.json and sweep.json ----------------------------------------------------------

template <>
struct Table<Summary> {
  static auto fields() {
    using S = Summary;
    return std::tuple{
        custom<S>(
            "schema_version", [](const S&) -> std::optional<json> { return kSchemaVersion; },
            [](const In& in, const char* key, S&) {
              if (!in.has(key)) return;  // before schema 2
              const In v = in.at(key);
              if (v.integer() > kSchemaVersion)
                v.fail("version " + std::to_string(v.integer()) +
                       " is newer than this roughgas reads (" + std::to_string(kSchemaVersion) +
                       ")");
            }),
        field("version", &S::version), field("scene", &S::scene),
        // 3 for spheres; absent for disks (2), so 2D files keep their bytes. Derived from the
        // scene (system.dimension) on reading.
        custom<S>("dimension",
                  [](const S& s) -> std::optional<json> {
                    if (s.scene.model.dimension == 2) return std::nullopt;
                    return s.scene.model.dimension;
                  }),
        field("replicas", &S::replicas),
        field("replica_range", &S::replica_range),  // a shard: [first, last)
        field("seed", &S::seed), field("cost", &S::cost),
        field("replica_failures", &S::replica_failures).optional_on_read(),
        // Derived from the scene (after_read).
        custom<S>("theory",
                  [](const S& s) -> std::optional<json> { return theory_of_summary(s.theory); }),
        field("observables", &S::observables), field("steady_state", &S::steady_state),
        field("fits", &S::fits).omitted_when_empty(),
        field("initial", &S::initial),  // null in a merge of old shards
        field("analysis", &S::analysis), field("structure", &S::structure),
        field("kick_cycle", &S::kick_cycle), field("target", &S::target),
        field("homogeneity", &S::homogeneity)};
  }
  static void after_read(const In& in, Summary& s) {
    // The scene the summary was made from started there (the resolved start).
    if (s.initial) {
      s.scene.model.T_tr0 = s.initial->T_tr;
      s.scene.model.T_rot0 = s.initial->T_rot;
    }
    try {
      s.theory = theory_for(s.scene);
    } catch (const std::exception& e) {  // a valid scene has one; never let a file abort
      in.fail(std::string("the mean-field theory of its scene: ") + e.what());
    }
  }
};

// A point: its summary's keys, with the varied values and its folder.
template <>
struct Table<SweepPoint> {
  static auto fields() {
    return std::tuple{field("summary", &SweepPoint::summary).flattened(),
                      field("point", &SweepPoint::values),
                      field("directory", &SweepPoint::directory)};
  }
};

template <>
struct Table<Sweep> {
  static auto fields() {
    return std::tuple{field("version", &Sweep::version), field("scene", &Sweep::scene_path),
                      field("vary", &Sweep::vary), field("points", &Sweep::points)};
  }
};

// ---- cost.json ----------------------------------------------------------------------------

template <>
struct Table<CostLevel> {
  static auto fields() {
    using L = CostLevel;
    return std::tuple{field("level", &L::level),
                      field("replicas", &L::replicas),
                      field("sample", &L::sample),
                      field("cpu_s", &L::cpu_s),
                      field("wall_s", &L::wall_s),
                      field("cpu_s_text", &L::cpu_s_text),
                      field("wall_s_text", &L::wall_s_text),
                      field("collisions", &L::collisions),
                      field("seed", &L::seed),
                      field("version", &L::version),
                      field("cost", &L::cost),
                      field("observables", &L::observables)};
  }
};

template <>
struct Table<CostScaling> {
  static auto fields() {
    using S = CostScaling;
    return std::tuple{field("exponent", &S::exponent),
                      field("log_prefactor", &S::log_prefactor),
                      field("points", &S::points),
                      field("exponent_error", &S::exponent_error),
                      field("exponent_text", &S::exponent_text),
                      field("first_error_text", &S::first_error_text),
                      field("last_error_text", &S::last_error_text),
                      field("target", &S::target),
                      field("target_cpu_s", &S::target_cpu_s),
                      field("target_text", &S::target_text)};
  }
};

template <>
struct Table<CostKnob> {
  static auto fields() {
    using K = CostKnob;
    return std::tuple{field("knob", &K::knob), field("setting", &K::setting),
                      field("cpu_s", &K::cpu_s), field("cost_text", &K::cost_text),
                      field("changes", &K::changes)};
  }
};

template <>
struct Table<CostStudy> {
  static auto fields() {
    using C = CostStudy;
    return std::tuple{field("version", &C::version),
                      field("scene", &C::scene),
                      field("levels", &C::levels),
                      field("scaling", &C::scaling),
                      field("knobs", &C::knobs),
                      field("analysis", &C::analysis),
                      field("description", &C::description),
                      field("knob_note", &C::knob_note),
                      field("advice", &C::advice)};
  }
};

// ---- paper.json ---------------------------------------------------------------------------

template <>
struct Table<PaperNotSimulated> {
  static auto fields() {
    return std::tuple{field("r_t", &PaperNotSimulated::r_t),
                      field("reason", &PaperNotSimulated::reason)};
  }
};

template <>
struct Table<PaperRecord> {
  static auto fields() {
    using P = PaperRecord;
    return std::tuple{field("version", &P::version),
                      field("mode", &P::mode),
                      field("parts", &P::parts),
                      field("description", &P::description),
                      field("analysis", &P::analysis),
                      field("targets", &P::targets),
                      field("first_batch", &P::first_batch),
                      field("max_replicas", &P::max_replicas),
                      field("fig2_note", &P::fig2_note),
                      field("not_simulated", &P::not_simulated).omitted_when_empty(),
                      field("wall_s", &P::wall_s),
                      field("planned_collisions", &P::planned_collisions),
                      field("full_run_estimate_s", &P::full_run_estimate_s),
                      field("full_run_estimate", &P::full_run_estimate),
                      field("caveats", &P::caveats)};
  }
};

}  // namespace json_fields

using json_fields::In;
using json_fields::read_object;
using json_fields::write_object;
using nlohmann::json;

json to_json(const analysis::Summary& s) {
  return write_object(s);
}

analysis::Summary summary_from_json(const json& j) {
  return read_object<analysis::Summary>(In(j, "summary"));
}

json replica_failures_json(const std::vector<analysis::ReplicaFailure>& failures) {
  return json_fields::Codec<std::vector<analysis::ReplicaFailure>>::write(failures);
}

json to_json(const analysis::Sweep& sweep) {
  return write_object(sweep);
}

analysis::Sweep sweep_from_json(const json& j) {
  return read_object<analysis::Sweep>(In(j, "sweep"));
}

json to_json(const analysis::CostStudy& cost) {
  return write_object(cost);
}

analysis::CostStudy cost_study_from_json(const json& j) {
  return read_object<analysis::CostStudy>(In(j, "cost"));
}

json to_json(const analysis::PaperRecord& paper) {
  return write_object(paper);
}

analysis::PaperRecord paper_record_from_json(const json& j) {
  return read_object<analysis::PaperRecord>(In(j, "paper"));
}

json theory_json(const analysis::Theory& theory) {
  return write_object(theory);
}

json theory_summary_json(const analysis::Theory& theory) {
  return json_fields::theory_of_summary(theory);
}

}  // namespace roughgas::reports
