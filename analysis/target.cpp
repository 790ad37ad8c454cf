#include "analysis/target.hpp"

#include <algorithm>
#include <cmath>

#include "scene/keys.hpp"

namespace roughgas::analysis {

double replicas_for_error(int n, double error, double wanted) {
  if (!(wanted > 0) || !std::isfinite(error)) return 2.0 * n;
  return n * (error / wanted) * (error / wanted);
}

double cost_for_error(double cost, double error, double wanted) {
  return cost * std::pow(error / wanted, 2.0);
}

TargetCheck check_targets(const std::vector<Target>& targets, const Summary& summary, int n) {
  TargetCheck c;
  c.need = n;
  for (const auto& t : targets) {
    TargetOutcome::Item item;
    item.key = t.key;
    item.wanted_text = target_text(t).substr(t.key.size() + 1);
    const auto* obs = summary.find(t.key);
    if (obs) {
      item.wanted = t.absolute(obs->value);
      item.error = obs->error;
    }
    item.met = item.error && std::isfinite(*item.error) && *item.error <= item.wanted;
    c.items.push_back(item);
    if (!obs) continue;
    c.all_met = c.all_met && item.met;
    if (!item.met)
      c.need =
          std::max(c.need, item.error ? replicas_for_error(n, *item.error, item.wanted) : 2.0 * n);
  }
  return c;
}

int next_batch(double need, int n, int threads, int cap) {
  double next = std::min(std::ceil(need * 1.1), 4.0 * n);
  next = std::ceil(next / threads) * threads;
  return static_cast<int>(std::clamp<double>(next, n + 1, cap));
}

}  // namespace roughgas::analysis
