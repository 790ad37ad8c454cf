#pragma once
// One curve's per-snapshot values, bin by bin: the sum and sum of squares over snapshots, so a
// replica's mean curve and its snapshot-to-snapshot spread come out, and replicas merge.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

namespace roughgas {
class ByteWriter;
class ByteReader;
}  // namespace roughgas

namespace roughgas::structure {

struct BinnedSeries {
  std::vector<double> sum, sum2;
  std::uint64_t n = 0;  // snapshots added

  explicit BinnedSeries(std::size_t bins = 0) : sum(bins, 0.0), sum2(bins, 0.0) {}
  std::size_t bins() const { return sum.size(); }
  void add(std::span<const double> v) {
    for (std::size_t k = 0; k < sum.size(); ++k) {
      sum[k] += v[k];
      sum2[k] += v[k] * v[k];
    }
    ++n;
  }
  double mean(std::size_t k) const { return n ? sum[k] / static_cast<double>(n) : 0.0; }
  // Standard error of mean(k) taking the snapshots as independent.
  double se(std::size_t k) const {
    if (n < 2) return 0.0;
    const double m = mean(k), nn = static_cast<double>(n);
    const double var = std::max(0.0, (sum2[k] / nn - m * m) * nn / (nn - 1));
    return std::sqrt(var / nn);
  }
};

void write(ByteWriter& w, const BinnedSeries& b);
BinnedSeries read_binned(ByteReader& r);

}  // namespace roughgas::structure
