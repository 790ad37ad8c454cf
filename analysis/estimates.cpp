#include "analysis/estimates.hpp"

#include <cmath>
#include <cstdio>

#include "format/value_error.hpp"
#include "stats/blocking.hpp"

namespace roughgas::analysis {

int error_digits(std::size_t replicas) {
  return replicas < 10 ? 1 : 2;
}

Observable make_observable(double value, double error, std::size_t replicas, std::string method) {
  Observable o;
  o.value = value;
  if (std::isfinite(error)) o.error = error;
  o.text = format::pdg_text(value, error, error_digits(replicas));
  o.method = std::move(method);
  return o;
}

std::string text_with_systematic(double value, double error, double systematic, int max_digits) {
  const auto parts = format::pdg_parts(value, error, max_digits);
  if (!parts.ok || !std::isfinite(systematic) || systematic < 0) return {};
  const std::string text = format::pdg_text(value, error, max_digits);
  char buf[64];
  const auto open = text.rfind('(');
  if (open != std::string::npos && text.find('.', open) != std::string::npos) {
    // "12.3(1.5)": the systematic keeps its decimal point too.
    std::snprintf(buf, sizeof buf, "(%.*f)", -parts.last_place, systematic);
  } else {
    const double scaled = std::round(systematic * std::pow(10.0, -parts.last_place));
    std::snprintf(buf, sizeof buf, "(%.0f)",
                  scaled * (parts.last_place > 0 ? std::pow(10.0, parts.last_place) : 1.0));
  }
  return text + buf;
}

Estimate estimate(const std::vector<const ReplicaResult*>& ok, const SeriesFn& series) {
  Estimate e;
  e.replicas = ok.size();
  double within2 = 0;
  int unreliable = 0;
  for (const auto* r : ok) {
    const auto b = stats::blocking_analysis(series(*r));
    e.per_replica.push_back(b.mean);
    within2 += b.se * b.se;
    unreliable += !b.reliable;
  }
  const auto between = stats::replica_mean_se(e.per_replica);
  e.value = between.mean;
  e.se_within = std::sqrt(within2) / static_cast<double>(ok.size());
  e.se_between = between.available ? between.se : NAN;
  e.error = between.available ? std::max(e.se_between, e.se_within) : e.se_within;
  char buf[256];
  if (between.available)
    std::snprintf(buf, sizeof buf,
                  "mean of %zu replica means; error = larger of replica-spread SE (%.3g) and "
                  "within-replica blocking SE (%.3g)%s",
                  ok.size(), e.se_between, e.se_within,
                  unreliable ? "; blocking plateau not reached in some replicas" : "");
  else  // one replica: no spread to quote (it was printed as "(nan)")
    std::snprintf(buf, sizeof buf,
                  "mean of %zu replica means; error = within-replica blocking SE (%.3g), no "
                  "replica spread with one replica%s",
                  ok.size(), e.se_within,
                  unreliable ? "; blocking plateau not reached in some replicas" : "");
  e.method = buf;
  return e;
}

Observable replica_mean(const std::vector<double>& per_replica, std::string method) {
  const auto se = stats::replica_mean_se(per_replica);
  return make_observable(se.mean, se.available ? se.se : NAN, per_replica.size(),
                         std::move(method));
}

}  // namespace roughgas::analysis
