#include "structure/contact_clusters.hpp"

#include <algorithm>
#include <numeric>

#include "structure/neighbours.hpp"

namespace roughgas::structure {

void ContactClusters::add(const engine::Snapshot& s) {
  const std::size_t n = s.x.size();
  std::vector<std::uint32_t> parent(n);
  std::iota(parent.begin(), parent.end(), 0u);
  const auto find = [&](std::uint32_t i) {
    while (parent[i] != i) i = parent[i] = parent[parent[i]];
    return i;
  };
  for_pairs(s.x, s.y, s.box, 2.0 + kGap, [&](std::size_t i, std::size_t j, double, double, double) {
    const auto a = find(static_cast<std::uint32_t>(i)), b = find(static_cast<std::uint32_t>(j));
    if (a != b) parent[std::max(a, b)] = std::min(a, b);
  });
  std::vector<std::uint32_t> size(n, 0);
  for (std::size_t i = 0; i < n; ++i) ++size[find(static_cast<std::uint32_t>(i))];
  double s2 = 0, largest = 0;
  for (std::uint32_t c : size) {
    if (c == 0) continue;
    ++counts_[std::min<std::size_t>(c, kSizes + 1) - 1];
    s2 += static_cast<double>(c) * c;
    largest = std::max(largest, static_cast<double>(c));
  }
  mean_size_.push_back(s2 / static_cast<double>(n));
  largest_.push_back(largest / static_cast<double>(n));
}

}  // namespace roughgas::structure
