#pragma once
// Streaming central moments {n, mean, M2, ..., M6} with exact pairwise merge (M5, M6 for the
// third Sonine coefficient, which needs the sixth moment).
//
// Why not Boost.Accumulators: in 1.74 it cannot merge, and its skewness/kurtosis are built
// from raw moments about zero, which cancel catastrophically for data far from zero (energies,
// temperatures). Here every update works with deviations from the running mean
// (Welford 1962, Pébay 2008), and merge() uses the Chan/Pébay pairwise formulas, so
// merge(A, B) equals streaming over A∪B up to rounding.
//
// Why a shift: the running mean of data at 1e8 is rounded to ulp(1e8) ≈ 1.5e-8 at every
// update, and that error enters every deviation, limiting M2 to ~1e-8 relative for unit
// spread. The samples are therefore stored as y = x − K with K the first sample (x − K is
// exact for nearby doubles), so the running mean is that of values of the size of the spread.
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <stdexcept>

namespace roughgas::stats {

class Moments {
 public:
  Moments() = default;

  // One sample (Pébay 2008, eq. 2.1-2.4 and 3.1 specialised to n_B = 1). Higher sums are
  // updated first because they need the old lower ones.
  void add(double x) {
    if (n_ == 0) shift_ = x;
    x -= shift_;
    const double n1 = static_cast<double>(n_);
    ++n_;
    const double n = static_cast<double>(n_);
    const double delta = x - mean_;
    const double delta_n = delta / n;
    const double delta_n2 = delta_n * delta_n;
    const double term1 = delta * delta_n * n1;
    mean_ += delta_n;
    // M_p += (n1 δ/n)^p + n1 (δ/n)^p + Σ_{k=1}^{p-2} C(p,k) (−δ/n)^k M_{p−k}.
    const double t = n1 * delta_n, t2 = t * t, d3 = delta_n2 * delta_n;
    m6_ += t2 * t2 * t2 + n1 * d3 * d3 - 6.0 * delta_n * m5_ + 15.0 * delta_n2 * m4_ -
           20.0 * d3 * m3_ + 15.0 * delta_n2 * delta_n2 * m2_;
    m5_ += t2 * t2 * t - n1 * delta_n2 * d3 - 5.0 * delta_n * m4_ + 10.0 * delta_n2 * m3_ -
           10.0 * d3 * m2_;
    m4_ += term1 * delta_n2 * (n * n - 3.0 * n + 3.0) + 6.0 * delta_n2 * m2_ - 4.0 * delta_n * m3_;
    m3_ += term1 * delta_n * (n - 2.0) - 3.0 * delta_n * m2_;
    m2_ += term1;
  }

  // Combine with another set (Chan et al. 1979; Pébay 2008). Not associative in floating
  // point: merge replicas in a fixed order (replica index) for reproducible output.
  void merge(const Moments& b) {
    if (b.n_ == 0) return;
    if (n_ == 0) {
      *this = b;
      return;
    }
    const double na = static_cast<double>(n_);
    const double nb = static_cast<double>(b.n_);
    const double n = na + nb;
    const double d = (b.shift_ - shift_) + (b.mean_ - mean_);
    const double d2 = d * d;
    const double m4 = m4_ + b.m4_ +
                      d2 * d2 * na * nb * (na * na - na * nb + nb * nb) / (n * n * n) +
                      6.0 * d2 * (na * na * b.m2_ + nb * nb * m2_) / (n * n) +
                      4.0 * d * (na * b.m3_ - nb * m3_) / n;
    const double m3 = m3_ + b.m3_ + d2 * d * na * nb * (na - nb) / (n * n) +
                      3.0 * d * (na * b.m2_ - nb * m2_) / n;
    const double m2 = m2_ + b.m2_ + d2 * na * nb / n;
    // Pébay 2008 eq. 3.1: M_p = M_pA + M_pB + Σ_{k=1}^{p-2} C(p,k) δ^k [(−b)^k M_{p−k,A} +
    // a^k M_{p−k,B}] + n a b (a^{p−1} − (−b)^{p−1}) δ^p with a = n_A/n, b = n_B/n.
    const double a = na / n, bb = nb / n, d3 = d2 * d, d4 = d2 * d2;
    const double a2 = a * a, b2 = bb * bb;
    const double m5 =
        m5_ + b.m5_ + 5.0 * d * (-bb * m4_ + a * b.m4_) + 10.0 * d2 * (b2 * m3_ + a2 * b.m3_) +
        10.0 * d3 * (-b2 * bb * m2_ + a2 * a * b.m2_) + n * a * bb * (a2 * a2 - b2 * b2) * d4 * d;
    const double m6 = m6_ + b.m6_ + 6.0 * d * (-bb * m5_ + a * b.m5_) +
                      15.0 * d2 * (b2 * m4_ + a2 * b.m4_) +
                      20.0 * d3 * (-b2 * bb * m3_ + a2 * a * b.m3_) +
                      15.0 * d4 * (b2 * b2 * m2_ + a2 * a2 * b.m2_) +
                      n * a * bb * (a2 * a2 * a + b2 * b2 * bb) * d4 * d2;
    mean_ += d * nb / n;
    m5_ = m5;
    m6_ = m6;
    m2_ = m2;
    m3_ = m3;
    m4_ = m4;
    n_ += b.n_;
  }

  std::uint64_t count() const { return n_; }
  // Sums of powers of deviations from the mean: M_k = Σ (x_i − x̄)^k.
  double m2() const { return m2_; }
  double m3() const { return m3_; }
  double m4() const { return m4_; }
  double m5() const { return m5_; }
  double m6() const { return m6_; }

  // Statistics that are undefined for the current n (or zero variance) return quiet NaN.
  double mean() const { return n_ > 0 ? shift_ + mean_ : nan(); }
  double variance() const {  // unbiased, divides by n − 1
    return n_ > 1 ? m2_ / static_cast<double>(n_ - 1) : nan();
  }
  double population_variance() const { return n_ > 0 ? m2_ / static_cast<double>(n_) : nan(); }
  double stddev() const { return std::sqrt(variance()); }
  // iid standard error of the mean; for time series use blocking.hpp instead.
  double standard_error() const {
    return n_ > 1 ? std::sqrt(variance() / static_cast<double>(n_)) : nan();
  }
  // Population (moment) skewness g1 = √n M3 / M2^{3/2}.
  double skewness() const {
    if (n_ < 2 || !(m2_ > 0.0)) return nan();
    return std::sqrt(static_cast<double>(n_)) * m3_ / std::pow(m2_, 1.5);
  }
  // Non-excess kurtosis n M4 / M2² (Gaussian → 3).
  double kurtosis() const {
    if (n_ < 2 || !(m2_ > 0.0)) return nan();
    return static_cast<double>(n_) * m4_ / (m2_ * m2_);
  }
  double excess_kurtosis() const { return kurtosis() - 3.0; }
  // Standardized sixth moment n² M6 / M2³ (Gaussian → 15).
  double standardized_sixth() const {
    if (n_ < 2 || !(m2_ > 0.0)) return nan();
    const double n = static_cast<double>(n_);
    return n * n * m6_ / (m2_ * m2_ * m2_);
  }

  // Exact state for checkpoints {n, K, mean − K, M2, ..., M6}: restoring it continues
  // bit-identically. n is stored as a double, exact up to 2^53. (For CSV use count(), mean(),
  // m2()…)
  std::array<double, 8> to_array() const {
    return {static_cast<double>(n_), shift_, mean_, m2_, m3_, m4_, m5_, m6_};
  }
  static Moments from_array(const std::array<double, 8>& a) {
    constexpr double max_exact = 9007199254740992.0;  // 2^53
    if (!(a[0] >= 0.0) || a[0] > max_exact || a[0] != std::floor(a[0]))
      throw std::invalid_argument("Moments::from_array: count must be an integer in [0, 2^53]");
    Moments m;
    m.n_ = static_cast<std::uint64_t>(a[0]);
    m.shift_ = a[1];
    m.mean_ = a[2];
    m.m2_ = a[3];
    m.m3_ = a[4];
    m.m4_ = a[5];
    m.m5_ = a[6];
    m.m6_ = a[7];
    return m;
  }

  friend bool operator==(const Moments&, const Moments&) = default;

 private:
  static double nan() { return std::numeric_limits<double>::quiet_NaN(); }

  std::uint64_t n_ = 0;
  double shift_ = 0.0;  // K: the first sample
  double mean_ = 0.0;   // mean of x − K
  double m2_ = 0.0;
  double m3_ = 0.0;
  double m4_ = 0.0;
  double m5_ = 0.0;
  double m6_ = 0.0;
};

}  // namespace roughgas::stats
