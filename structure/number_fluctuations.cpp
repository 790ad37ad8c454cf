#include "structure/number_fluctuations.hpp"

#include <algorithm>

namespace roughgas::structure {

NumberFluctuations::NumberFluctuations(double L) {
  for (int m : {2, 3, 4, 5, 6, 8, 10, 12, 16, 20, 24, 32, 40, 48, 64, 80, 96, 128, 160, 192, 256})
    if (L / m >= kMinSide) m_.push_back(m);
  ratio_ = BinnedSeries(m_.size());
}

void NumberFluctuations::add(const engine::Snapshot& s) {
  std::vector<double> out(m_.size(), 0.0);
  std::vector<double> counts;
  for (std::size_t k = 0; k < m_.size(); ++k) {
    const int m = m_[k];
    const double w = s.box / m;
    counts.assign(static_cast<std::size_t>(m) * static_cast<std::size_t>(m), 0.0);
    for (std::size_t j = 0; j < s.x.size(); ++j) {
      const int cx = std::min(m - 1, static_cast<int>(s.x[j] / w));
      const int cy = std::min(m - 1, static_cast<int>(s.y[j] / w));
      counts[static_cast<std::size_t>(cy * m + cx)] += 1.0;
    }
    double mean = 0, var = 0;
    for (double c : counts) mean += c;
    mean /= static_cast<double>(counts.size());
    for (double c : counts) var += (c - mean) * (c - mean);
    var /= static_cast<double>(counts.size());
    out[k] = mean > 0 ? var / mean : 0.0;
  }
  ratio_.add(out);
}

}  // namespace roughgas::structure
