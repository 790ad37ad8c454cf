#include "app/cli.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <set>
#include <string_view>
#include <system_error>

#include <CLI/CLI.hpp>

#include "analysis/summary.hpp"
#include "analysis/version.hpp"
#include "scene/keys.hpp"
#include "scene/parser.hpp"

namespace roughgas::app {
namespace {

// Numbers are taken as strings and converted here so every message has the same shape.
template <class T>
std::optional<T> to_number(std::string_view s) {
  T v{};
  const char* b = s.data();
  const char* e = s.data() + s.size();
  if (!s.empty() && s.front() == '+') ++b;  // from_chars refuses a leading '+'
  const auto res = std::from_chars(b, e, v);
  if (b == e || res.ec != std::errc{} || res.ptr != e) return std::nullopt;
  return v;
}

int positive_int(std::string_view option, const std::string& text) {
  const auto v = to_number<int>(text);
  if (!v || *v < 1)
    throw InputError(std::string(option) + " " + text + ": expected an integer >= 1");
  return *v;
}

// "N" or "A:B" (replicas A .. B-1).
void parse_replicas(const std::string& text, CommandLine& cl) {
  const auto colon = text.find(':');
  if (colon == std::string::npos) {
    cl.replicas = positive_int("--replicas", text);
    return;
  }
  const auto a = to_number<int>(std::string_view(text).substr(0, colon));
  const auto b = to_number<int>(std::string_view(text).substr(colon + 1));
  if (!a || !b || *a < 0 || *a >= *b) {
    throw InputError(
        "--replicas " + text +
        ": expected N >= 1 or a replica range A:B with 0 <= A < B (replicas A to B-1)");
  }
  cl.replica_range = std::pair{*a, *b};
}

std::pair<std::string, std::string> split_key_value(std::string_view option,
                                                    const std::string& text,
                                                    std::string_view example) {
  const auto eq = text.find('=');
  if (eq == std::string::npos || eq == 0 || text.find_first_not_of(" \t") == eq) {
    throw InputError(std::string(option) + " " + text + ": expected KEY=VALUE, e.g. " +
                     std::string(option) + " " + std::string(example));
  }
  return {text.substr(0, eq), text.substr(eq + 1)};
}

// Edit distance (insertions, deletions, substitutions), for "did you mean".
std::size_t edit_distance(std::string_view a, std::string_view b) {
  std::vector<std::size_t> row(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) row[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    std::size_t diag = row[0];
    row[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const std::size_t up = row[j];
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diag + (a[i - 1] != b[j - 1])});
      diag = up;
    }
  }
  return row[b.size()];
}

// "; did you mean --threads?" for the first --option of argv that `app` does not know but one
// of its options is close to (a typo); empty otherwise.
std::string option_suggestion(const CLI::App& app, int argc, const char* const* argv) {
  std::vector<std::string> known;
  for (const CLI::Option* o : app.get_options())
    for (const auto& n : o->get_lnames()) known.push_back("--" + n);
  for (int i = 1; i < argc; ++i) {
    std::string word = argv[i];
    if (word.rfind("--", 0) != 0 || word.size() < 3) continue;
    word = word.substr(0, word.find('='));
    if (std::find(known.begin(), known.end(), word) != known.end()) continue;
    std::string best;
    std::size_t best_d = 3;  // at most 2 edits
    for (const auto& k : known) {
      const std::size_t d = edit_distance(word, k);
      if (d < best_d) best_d = d, best = k;
    }
    if (!best.empty()) return "; did you mean " + best + "?";
  }
  return {};
}

}  // namespace

std::string version_string() {
  return ::roughgas::version();
}

CommandLine parse_command_line(int argc, const char* const* argv) {
  CommandLine cl;
  CLI::App app{"roughgas: event-driven simulation of driven rough granular gases in 2D",
               "roughgas"};
  app.require_subcommand(0, 1);
  app.footer("Exit codes: 0 success, 2 bad input, other: a failure inside a run.");
  bool version = false;
  app.add_flag("--version", version, "print the version and exit");

  std::string replicas_text, threads_text, seed_text, checkpoint_text, fit_range_text,
      fit_method_text;
  std::vector<std::string> vary_text, target_text;

  auto scene_arg = [&](CLI::App* sub, bool required = true) {
    auto* o = sub->add_option("SCENE", cl.scene, "scene file (TOML)");
    if (required) o->required();
  };
  auto set_option = [&](CLI::App* sub) {
    sub->add_option("--set", cl.sets, "override a scene key, e.g. --set collision.r=0.1")
        ->type_name("KEY=VALUE")
        ->expected(1)
        ->allow_extra_args(false)
        ->take_all();
  };
  auto threads_option = [&](CLI::App* sub) {
    sub->add_option("--threads", threads_text, "worker threads (default: all cores)")
        ->type_name("T");
  };
  auto replace_flag = [&](CLI::App* sub) {
    sub->add_flag("--replace", cl.replace,
                  "the output folder may hold an earlier run: remove its files first");
  };
  // The options run, sweep and cost share.
  auto run_options = [&](CLI::App* sub, bool scene_required = true) {
    scene_arg(sub, scene_required);
    sub->add_option("--replicas", replicas_text,
                    "replicas N (overrides run.replicas), or A:B to run only replicas A..B-1 "
                    "as a shard for merge")
        ->type_name("N|A:B");
    threads_option(sub);
    sub->add_option("--seed", seed_text, "base seed (overrides run.seed)")->type_name("S");
    sub->add_option("--out", cl.out, "output directory")->type_name("DIR");
    set_option(sub);
    sub->add_flag("--quiet", cl.quiet, "no progress on stderr");
    sub->add_option("--checkpoint-every", checkpoint_text,
                    "write a checkpoint every SECONDS of wall time (0: never)")
        ->type_name("SECONDS");
    sub->add_option("--resume", cl.resume,
                    "continue the run checkpointed in DIR; a finished run in DIR with "
                    "--replicas N grows to N replicas (SCENE may be left out)")
        ->type_name("DIR");
    replace_flag(sub);
  };

  // run and sweep: --target KEY=ERROR grows the ensemble (run.target, run.max_replicas).
  auto grow_option = [&](CLI::App* sub) {
    sub->add_option("--target", target_text,
                    "KEY=ERROR or KEY=ERROR%: add replicas in batches until the standard error "
                    "of observable KEY is at most ERROR (absolute, or % of the value), at most "
                    "run.max_replicas (sets run.target)")
        ->type_name("KEY=ERROR")
        ->expected(1)
        ->allow_extra_args(false)
        ->take_all();
  };
  CLI::App* run = app.add_subcommand("run", "simulate a scene and write DIR/summary.json");
  run_options(run, false);  // SCENE: required unless --resume names a finished run
  grow_option(run);

  CLI::App* sweep = app.add_subcommand("sweep", "run a scene over a grid of key values");
  run_options(sweep);
  grow_option(sweep);
  sweep
      ->add_option("--vary", vary_text,
                   "KEY=V1,V2,... (repeat for a grid), e.g. --vary collision.r=0.1,0.5,0.9")
      ->type_name("KEY=V1,V2,...")
      ->expected(1)
      ->take_all()
      ->required();

  CLI::App* theory = app.add_subcommand(
      "theory", "mean-field prediction as JSON on stdout; with --vary a table in DIR");
  scene_arg(theory);
  set_option(theory);
  theory
      ->add_option("--vary", vary_text,
                   "KEY=V1,V2,... (repeat for a grid): DIR/theory.csv and DIR/theory.json, one "
                   "row per point, as sweep varies them")
      ->type_name("KEY=V1,V2,...")
      ->expected(1)
      ->take_all();
  theory->add_option("--out", cl.out, "output directory (with --vary)")->type_name("DIR");
  theory->add_flag("--quiet", cl.quiet, "print nothing on success");
  replace_flag(theory);

  CLI::App* report = app.add_subcommand("report", "rebuild the report from saved results");
  report->add_option("DIR", cl.dir, "output directory of an earlier run or sweep")->required();
  report
      ->add_option("--fit-range", fit_range_text,
                   "re-fit alpha_omega and alpha_v from DIR's saved histograms, using only x/σ in "
                   "[A, B] (e.g. -4:4; all: every bin), without rerunning the simulation")
      ->type_name("A:B");
  report
      ->add_option("--fit-method", fit_method_text,
                   "re-fit with likelihood (binned Poisson likelihood, the default) or "
                   "least-squares (the paper's fit; biased)")
      ->type_name("M");
  threads_option(report);

  CLI::App* merge = app.add_subcommand("merge", "combine replica shards (--replicas A:B) into OUT");
  merge->add_option("OUT", cl.out, "output directory for the merged result")->required();
  merge->add_option("SHARD", cl.shards, "shard output directories")->required();
  merge->add_flag("--quiet", cl.quiet, "print nothing on success");
  threads_option(merge);
  replace_flag(merge);

  CLI::App* cost = app.add_subcommand("cost", "estimate the replicas and time a target needs");
  run_options(cost);
  cost->add_option("--target", target_text,
                   "KEY=ERROR: wanted standard error of an observable, absolute or in % of "
                   "its value, e.g. alpha_v=0.02 or R=0.5%")
      ->type_name("KEY=ERROR")
      ->expected(1)
      ->take_all();

  CLI::App* paper = app.add_subcommand("paper", "reproduce the paper's figures and tables");
  paper->add_option("--out", cl.out, "output directory")->type_name("DIR")->required();
  paper->add_flag("--quick", cl.quick,
                  "N = 1024 instead of the paper's 11025 and no target errors: about 40 s "
                  "instead of about 10 min on 2 cores");
  threads_option(paper);
  set_option(paper);
  paper->add_flag("--quiet", cl.quiet, "no progress on stderr");
  replace_flag(paper);

  for (int i = 0; i < argc; ++i) cl.argv.emplace_back(argv[i]);

  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp&) {
    cl.command = "help";
    cl.help_text = app.help();
    return cl;
  } catch (const CLI::CallForAllHelp&) {
    cl.command = "help";
    cl.help_text = app.help("", CLI::AppFormatMode::All);
    return cl;
  } catch (const CLI::ParseError& e) {
    const auto subs = app.get_subcommands();
    const CLI::App* in = subs.empty() ? &app : subs.front();
    const std::string where = subs.empty() ? "roughgas" : "roughgas " + in->get_name();
    // The caller says "roughgas: " once; a subcommand's message names it.
    throw InputError((subs.empty() ? std::string() : where + ": ") + e.what() +
                     option_suggestion(*in, argc, argv) + " (see " + where + " --help)");
  }
  if (version) {
    cl.command = "version";
    cl.help_text = "roughgas " + version_string() + "\n";
    return cl;
  }
  const auto subs = app.get_subcommands();
  if (subs.empty()) {
    throw InputError(
        "no command given: expected one of run, sweep, theory, report, merge, cost, paper (see "
        "roughgas --help)");
  }
  cl.command = subs.front()->get_name();
  if (cl.command == "run" && cl.scene.empty() && cl.resume.empty())
    throw InputError(
        "roughgas run: SCENE is required (or --resume DIR of a finished run with "
        "--replicas N) (see roughgas run --help)");

  if (!replicas_text.empty()) parse_replicas(replicas_text, cl);
  if (!threads_text.empty()) cl.threads = positive_int("--threads", threads_text);
  if (!seed_text.empty()) {
    cl.seed = to_number<std::uint64_t>(seed_text);
    if (!cl.seed)
      throw InputError("--seed " + seed_text +
                       ": expected an integer 0 <= S <= 18446744073709551615");
  }
  cl.refit = !fit_range_text.empty() || !fit_method_text.empty();
  if (!fit_range_text.empty() && fit_range_text != "all") {
    const auto colon = fit_range_text.find(':');
    const auto a = to_number<double>(std::string_view(fit_range_text).substr(0, colon));
    const auto b = colon == std::string::npos
                       ? std::nullopt
                       : to_number<double>(std::string_view(fit_range_text).substr(colon + 1));
    if (!a || !b || !std::isfinite(*a) || !std::isfinite(*b) || !(*a < *b))
      throw InputError("--fit-range " + fit_range_text +
                       ": expected A:B, two numbers with A < B (x/σ, e.g. -4:4), or all");
    cl.fit_window = std::pair{*a, *b};
  }
  if (!fit_method_text.empty()) {
    if (!analysis::fit_method_from_name(fit_method_text))
      throw InputError("--fit-method " + fit_method_text +
                       ": expected likelihood or least-squares");
    cl.fit_method = fit_method_text;
  }
  if (!checkpoint_text.empty()) {
    const auto s = to_number<double>(checkpoint_text);
    if (!s || !std::isfinite(*s) || *s < 0)
      throw InputError("--checkpoint-every " + checkpoint_text +
                       ": expected a number of seconds >= 0 (0: never)");
    cl.checkpoint_every = *s;
  }
  for (const auto& s : cl.sets) split_key_value("--set", s, "collision.r=0.1");

  std::set<std::string> varied;
  for (const auto& v : vary_text) {
    auto [key, list] = split_key_value("--vary", v, "collision.r=0.1,0.5,0.9");
    std::vector<std::string> values = split_value_list(list);
    for (const auto& value : values)
      if (value.empty())
        throw InputError("--vary " + v + ": empty value in the list (expected KEY=V1,V2,...)");
    if (!varied.insert(key).second)
      throw InputError("--vary " + v + ": " + key + " is varied twice");
    cl.vary.emplace_back(key, std::move(values));
  }
  if ((cl.command == "run" || cl.command == "sweep") && !target_text.empty()) {
    // One --set of the scene key, which checks each KEY=ERROR (known observable, ERROR > 0).
    std::string list;
    for (const auto& t : target_text) {
      split_key_value("--target", t, "alpha_omega=0.06");
      if (t.find_first_of("\"\\") != std::string::npos)
        throw InputError("--target " + t + ": expected KEY=ERROR or KEY=ERROR%");
      list += (list.empty() ? "\"" : ", \"") + t + "\"";
    }
    cl.sets.push_back("run.target=[" + list + "]");
    return cl;
  }
  for (const auto& t : target_text) {
    split_key_value("--target", t, "alpha_v=0.02");
    Target target;  // cost: the same KEY=ERROR or KEY=ERROR% as run.target
    if (const std::string why = parse_target(t, target); !why.empty())
      throw InputError("--target " + t + ": " + why);
    cl.targets.push_back(target);
  }
  return cl;
}

}  // namespace roughgas::app
