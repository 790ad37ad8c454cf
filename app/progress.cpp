#include "app/progress.hpp"

#include <unistd.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <map>
#include <regex>

#include "ensemble/memory.hpp"

namespace roughgas::app {

namespace {

using Clock = std::chrono::steady_clock;

constexpr std::array<std::string_view, 6> kPhaseLabels = {"prepare", "equilibrate", "sample",
                                                          "analyse", "bootstrap",   "figures"};

// The one progress line of this process.
struct LineState {
  bool open = false;  // a redrawn line is on the terminal
  int phase = -1;     // the phase of the last line printed
  Clock::time_point last = Clock::now() - std::chrono::hours(1);
};
LineState& line_state() {
  static LineState s;
  return s;
}

std::string seconds_text(double s) {
  char buf[40];
  if (!std::isfinite(s)) return "?";
  if (s < 90) {
    std::snprintf(buf, sizeof buf, "%.0f s", std::max(s, 1.0));
  } else if (s < 5400) {
    std::snprintf(buf, sizeof buf, "%.0f min", s / 60);
  } else if (s < 48 * 3600.0) {
    std::snprintf(buf, sizeof buf, "%.1f h", s / 3600);
  } else {
    std::snprintf(buf, sizeof buf, "%.0f days", s / 86400);
  }
  return buf;
}

std::string bytes_text(double b) {
  char buf[40];
  if (b < 1e6) {
    std::snprintf(buf, sizeof buf, "%.0f kB", b / 1e3);
  } else if (b < 1e9) {
    std::snprintf(buf, sizeof buf, "%.0f MB", b / 1e6);
  } else {
    std::snprintf(buf, sizeof buf, "%.1f GB", b / 1e9);
  }
  return buf;
}

std::string count_text(double n) {
  char buf[40];
  if (n < 1e4) {
    std::snprintf(buf, sizeof buf, "%.0f", n);
  } else if (n < 1e9) {
    std::snprintf(buf, sizeof buf, "%.3g M", n / 1e6);
  } else {
    std::snprintf(buf, sizeof buf, "%.3g G", n / 1e9);
  }
  return buf;
}

// The text without its explanatory notes: parenthesized groups that start with a letter
// ("(Student-t threshold 9.2 at 3 dof)", "(errors from blocking ...)"); "1.13(35)" stays.
std::string without_notes(const std::string& t) {
  std::string out;
  for (std::size_t i = 0; i < t.size(); ++i) {
    if (t[i] == '(' && i + 1 < t.size() && std::isalpha(static_cast<unsigned char>(t[i + 1]))) {
      int depth = 0;
      std::size_t j = i;
      for (; j < t.size(); ++j) {
        if (t[j] == '(') ++depth;
        if (t[j] == ')' && --depth == 0) break;
      }
      while (!out.empty() && out.back() == ' ') out.pop_back();
      i = j;
      continue;
    }
    out += t[i];
  }
  return out;
}

// Split at "; " outside parentheses.
std::vector<std::string> top_level_parts(const std::string& t) {
  std::vector<std::string> parts;
  std::string cur;
  int depth = 0;
  for (std::size_t i = 0; i < t.size(); ++i) {
    if (t[i] == '(') ++depth;
    if (t[i] == ')') --depth;
    if (depth == 0 && t.compare(i, 2, "; ") == 0) {
      parts.push_back(cur);
      cur.clear();
      ++i;
      continue;
    }
    cur += t[i];
  }
  if (!cur.empty()) parts.push_back(cur);
  return parts;
}

std::string clipped(std::string s, std::size_t n = 200) {
  if (s.size() > n) s = s.substr(0, n - 3) + "...";
  return s;
}

}  // namespace

std::string_view phase_label(Phase phase) {
  return kPhaseLabels[static_cast<std::size_t>(phase)];
}

void progress_line(bool quiet, Phase phase, std::string_view detail, bool last) {
  if (quiet) return;
  auto& st = line_state();
  const bool tty = isatty(2);
  const int ph = static_cast<int>(phase);
  const auto now = Clock::now();
  // In a log: every new phase, its last line, and otherwise at most every 10 s.
  if (!tty && ph == st.phase && !last && now - st.last < std::chrono::seconds(10)) return;
  st.last = now;
  st.phase = ph;
  const auto label = phase_label(phase);
  if (tty) {
    std::fprintf(stderr, "\r%.*s: %.*s\033[K", static_cast<int>(label.size()), label.data(),
                 static_cast<int>(detail.size()), detail.data());
    st.open = true;
  } else {
    std::fprintf(stderr, "%.*s: %.*s\n", static_cast<int>(label.size()), label.data(),
                 static_cast<int>(detail.size()), detail.data());
  }
}

void end_progress_line(bool quiet) {
  auto& st = line_state();
  if (quiet || !st.open) return;
  std::fprintf(stderr, "\r\033[K");
  st.open = false;
}

EnsembleProgress::EnsembleProgress(bool quiet, const Scene& scene, int /*replicas*/, int threads)
    : quiet_(quiet), threads_(std::max(threads, 1)) {
  const double span = scene.run.equilibrate + scene.run.sample;
  per_replica_ = span * scene.model.N / 2.0;
  equilibrate_share_ = span > 0 ? scene.run.equilibrate / span : 0.0;
}

void EnsembleProgress::operator()(const Progress& p) {
  if (quiet_) return;
  const double rate = p.elapsed_s > 0 ? p.collisions / p.elapsed_s : 0.0;
  const double expected = per_replica_ * p.total;
  const double left = std::max(expected - static_cast<double>(p.collisions), 0.0);
  // The running replicas move together: their mean progress says which phase they are in.
  const int running = std::min(threads_, p.total - p.done);
  const double in_running = static_cast<double>(p.collisions) - per_replica_ * p.done;
  const bool equilibrating =
      running > 0 && in_running < equilibrate_share_ * per_replica_ * running;
  char buf[200];
  if (p.preparing_disks > 0 && p.collisions == 0) {
    std::snprintf(buf, sizeof buf, "%s disks of %d replica%s (lattice, cells, first predictions)",
                  count_text(static_cast<double>(p.preparing_disks)).c_str(), running,
                  running == 1 ? "" : "s");
    progress_line(false, Phase::prepare, buf);
    return;
  }
  if (rate > 0) {
    std::snprintf(buf, sizeof buf, "replicas %d/%d done, %.2f M collisions/s, ETA %s", p.done,
                  p.total, rate / 1e6,
                  p.done == p.total ? "0 s" : seconds_text(left / rate).c_str());
  } else {
    std::snprintf(buf, sizeof buf, "replicas %d/%d done, no collision yet", p.done, p.total);
  }
  const bool last = p.done == p.total;
  progress_line(false, equilibrating ? Phase::equilibrate : Phase::sample, buf, last);
  if (last) end_progress_line(false);
}

void analysis_progress(bool quiet, std::string_view step, int done, int total) {
  if (quiet) return;
  char buf[160];
  if (step == "bootstrap") {
    // Adaptive: it stops once the error is stable, so `total` is only the most it may make.
    if (done >= total) {
      std::snprintf(buf, sizeof buf, "%d resamples", done);
    } else if (done == 0) {
      std::snprintf(buf, sizeof buf, "started (adaptive, at most %d resamples)", total);
    } else {
      std::snprintf(buf, sizeof buf, "%d resamples (adaptive, at most %d)", done, total);
    }
    progress_line(false, Phase::bootstrap, buf, done >= total);
    return;
  }
  std::snprintf(buf, sizeof buf, "%.*s %d/%d", static_cast<int>(step.size()), step.data(), done,
                total);
  progress_line(false, Phase::analyse, buf, done >= total);
}

double assumed_rate_per_thread(int N) {
  // One idle core, rough driven disks at nu = 0.34: the engine's rates of docs/performance.md
  // ("Compared with other codes", lower ends: 2.2, 2.0, 1.4, 0.96 M/s at N = 10^3..10^6)
  // scaled to the demo's end-to-end 1.68 M per CPU second (spin kicks, sampling, statistics);
  // log-linear in N between, and beyond 10^6 the last decade's fall continued.
  static constexpr std::array<std::pair<double, double>, 4> kRates = {
      {{3, 1.68e6}, {4, 1.53e6}, {5, 1.07e6}, {6, 0.73e6}}};
  const double x = std::log10(std::max(N, 1));
  if (x <= kRates.front().first) return kRates.front().second;
  for (std::size_t i = 1; i < kRates.size(); ++i)
    if (x <= kRates[i].first) {
      const auto [x0, r0] = kRates[i - 1];
      const auto [x1, r1] = kRates[i];
      return r0 * std::pow(r1 / r0, (x - x0) / (x1 - x0));
    }
  const auto [x0, r0] = kRates[2];
  const auto [x1, r1] = kRates[3];
  return r1 * std::pow(r1 / r0, (x - x1) / (x1 - x0));
}

std::string estimate_line(const Scene& scene, int replicas, int threads) {
  replicas = std::max(replicas, 0);
  const int concurrent = std::max(std::min(threads, replicas), 1);
  const double per_replica = (scene.run.equilibrate + scene.run.sample) * scene.model.N / 2.0;
  const double rate = assumed_rate_per_thread(scene.model.N);
  // Replicas run in waves of `concurrent`; each takes per_replica / rate.
  const double waves = std::ceil(static_cast<double>(replicas) / concurrent);
  const double seconds = waves * per_replica / rate;
  const auto memory = estimate_ensemble_memory(scene, concurrent, replicas);
  return "estimate: " + std::to_string(replicas) + " replicas x " + count_text(per_replica) +
         " collisions on " + std::to_string(concurrent) + " thread" + (concurrent > 1 ? "s" : "") +
         ": simulation about " + seconds_text(seconds) + " (at " + count_text(rate) +
         " collisions/s per idle core; the progress line measures it), peak memory about " +
         bytes_text(static_cast<double>(memory.total));
}

std::vector<std::string> steady_state_lines(const analysis::SteadyStateVerdict& v) {
  std::vector<std::string> lines{std::string("steady state: ") + v.text()};
  // Each part of the detail either opens an observable's test ("[replica k: ]NAME drift ...",
  // "NAME: too few samples ...") or continues the one before ("linear trend ..."); anything
  // else (the theory, failed replicas) is a line of its own.
  static const std::regex opens(R"(^(replica ([0-9]+): )?([A-Za-z][A-Za-z0-9_]*)( drift|: )(.*)$)");
  struct Test {
    std::string pooled;                                  // the pooled test's clauses
    std::map<int, std::vector<std::string>> by_replica;  // per-replica clauses
  };
  std::vector<std::pair<std::string, Test>> tests;
  std::vector<std::string> other;
  Test* current = nullptr;
  int replica = -1;
  for (const auto& part : top_level_parts(without_notes(v.detail))) {
    std::smatch m;
    if (std::regex_match(part, m, opens)) {
      const std::string name = m[3].str();
      auto it = std::find_if(tests.begin(), tests.end(), [&](auto& t) { return t.first == name; });
      if (it == tests.end()) it = tests.insert(tests.end(), {name, Test{}});
      current = &it->second;
      replica = m[1].matched ? std::stoi(m[2].str()) : -1;
      const std::string rest = (m[4].str() == " drift" ? "drift" : "") + m[5].str();
      if (replica < 0)
        current->pooled = rest;
      else
        current->by_replica[replica].push_back(rest);
    } else if (current && part.rfind("linear trend", 0) == 0) {
      if (replica < 0)
        current->pooled += "; " + part;
      else
        current->by_replica[replica].push_back(part);
    } else {
      current = nullptr;
      other.push_back(part);
    }
  }
  for (const auto& [name, t] : tests) {
    if (t.by_replica.empty()) {
      lines.push_back("  " + name + ": " + clipped(t.pooled));
      continue;
    }
    // Each replica on its own (too few to pool): one word per replica.
    std::string line = "  " + name + ", each replica alone:";
    for (const auto& [k, clauses] : t.by_replica) {
      std::string all;
      for (const auto& c : clauses) all += c + " ";
      const bool beyond = all.find("beyond") != std::string::npos;
      const bool short_ =
          all.find("too short") != std::string::npos || all.find("too few") != std::string::npos;
      line += " replica " + std::to_string(k) + " " +
              (beyond   ? "beyond 3σ"
               : short_ ? "too short to decide"
                        : "within 3σ") +
              (beyond && short_ ? " (too short to decide)" : "") + ",";
    }
    line.pop_back();
    lines.push_back(clipped(line));
  }
  for (const auto& o : other) lines.push_back("  " + clipped(o));
  return lines;
}

}  // namespace roughgas::app
