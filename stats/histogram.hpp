#pragma once
// Fixed-edge histogram with integer counts, mergeable across replicas.
//
// Why not Boost.Accumulators' density: it derives its edges from the first samples, so two
// replicas get different edges and cannot be merged. Why not GSL: it silently drops
// out-of-range samples. Here edges are fixed at construction ([lo, hi) in `bins` equal bins,
// identical in every replica by construction), and nothing is dropped: under/overflow and NaN
// have their own counters, so total() always equals the number of add() calls.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <stdexcept>
#include <utility>
#include <vector>

namespace roughgas::stats {

class Histogram {
 public:
  Histogram(double lo, double hi, std::size_t bins) : lo_(lo), hi_(hi), counts_(bins, 0) {
    if (!std::isfinite(lo) || !std::isfinite(hi) || !(lo < hi))
      throw std::invalid_argument("Histogram: need finite lo < hi");
    if (bins == 0) throw std::invalid_argument("Histogram: need at least one bin");
  }

  // Restores a histogram from its serialised form (checkpoints).
  static Histogram from_counts(double lo, double hi, std::vector<std::uint64_t> counts,
                               std::uint64_t underflow, std::uint64_t overflow, std::uint64_t nan) {
    Histogram h(lo, hi, counts.size());
    h.counts_ = std::move(counts);
    h.underflow_ = underflow;
    h.overflow_ = overflow;
    h.nan_ = nan;
    return h;
  }

  void add(double x) {
    if (std::isnan(x)) {
      ++nan_;
    } else if (x < lo_) {
      ++underflow_;
    } else if (x >= hi_) {
      ++overflow_;
    } else {
      ++counts_[index(x)];
    }
  }

  // Adds counts bin by bin; exact (integers), so the merge order does not matter.
  void merge(const Histogram& o) {
    if (o.lo_ != lo_ || o.hi_ != hi_ || o.counts_.size() != counts_.size())
      throw std::invalid_argument("Histogram::merge: edges or bin count differ");
    for (std::size_t i = 0; i < counts_.size(); ++i) counts_[i] += o.counts_[i];
    underflow_ += o.underflow_;
    overflow_ += o.overflow_;
    nan_ += o.nan_;
  }

  double lo() const { return lo_; }
  double hi() const { return hi_; }
  std::size_t bins() const { return counts_.size(); }
  double bin_width() const { return (hi_ - lo_) / static_cast<double>(counts_.size()); }
  // Lower edge of bin i; bin_lo(bins()) == hi() exactly. add() assigns x to bin i iff
  // bin_lo(i) <= x < bin_lo(i + 1), with these very doubles.
  double bin_lo(std::size_t i) const {
    if (i >= counts_.size()) return hi_;
    return lo_ + (hi_ - lo_) * (static_cast<double>(i) / static_cast<double>(counts_.size()));
  }
  double bin_hi(std::size_t i) const { return bin_lo(i + 1); }
  double bin_center(std::size_t i) const { return 0.5 * (bin_lo(i) + bin_hi(i)); }
  // All bins() + 1 edges.
  std::vector<double> edges() const {
    std::vector<double> e(counts_.size() + 1);
    for (std::size_t i = 0; i < e.size(); ++i) e[i] = bin_lo(i);
    return e;
  }

  const std::vector<std::uint64_t>& counts() const { return counts_; }
  std::uint64_t count(std::size_t i) const { return counts_.at(i); }
  std::uint64_t underflow() const { return underflow_; }
  std::uint64_t overflow() const { return overflow_; }
  std::uint64_t nan() const { return nan_; }
  // Samples that landed in [lo, hi).
  std::uint64_t in_range() const {
    std::uint64_t s = 0;
    for (auto c : counts_) s += c;
    return s;
  }
  // Every add() call: in_range() + underflow() + overflow() + nan().
  std::uint64_t total() const { return in_range() + underflow_ + overflow_ + nan_; }

  friend bool operator==(const Histogram&, const Histogram&) = default;

 private:
  // x is in [lo, hi). The quick estimate can be off by one near an edge through rounding;
  // the correction makes membership agree exactly with bin_lo().
  std::size_t index(double x) const {
    const std::size_t nb = counts_.size();
    double f = (x - lo_) / (hi_ - lo_) * static_cast<double>(nb);
    std::size_t i = f <= 0.0 ? 0 : static_cast<std::size_t>(f);
    if (i >= nb) i = nb - 1;
    while (i > 0 && x < bin_lo(i)) --i;
    while (i + 1 < nb && x >= bin_lo(i + 1)) ++i;
    return i;
  }

  double lo_;
  double hi_;
  std::vector<std::uint64_t> counts_;
  std::uint64_t underflow_ = 0;
  std::uint64_t overflow_ = 0;
  std::uint64_t nan_ = 0;
};

}  // namespace roughgas::stats
