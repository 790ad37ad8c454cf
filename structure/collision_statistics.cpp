#include "structure/collision_statistics.hpp"

#include <cmath>

namespace roughgas::structure {

CollisionStatistics::CollisionStatistics(double T_ref) {
  log_.bin_width = std::sqrt(T_ref) / kPerSigma;
  log_.counts.assign(kBins, 0);
}

void CollisionStatistics::mark() {
  if (open_) {
    const double dn = static_cast<double>(log_.n - n0_);
    un_mean_.push_back(dn > 0 ? (log_.sum - sum0_) / dn : 0.0);
    un2_mean_.push_back(dn > 0 ? (log_.sum2 - sum20_) / dn : 0.0);
    count_.push_back(dn);
  }
  open_ = true;
  n0_ = log_.n;
  sum0_ = log_.sum;
  sum20_ = log_.sum2;
}

}  // namespace roughgas::structure
