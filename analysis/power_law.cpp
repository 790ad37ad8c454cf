#include "analysis/power_law.hpp"

#include <cmath>
#include <stdexcept>
#include <vector>

namespace roughgas::analysis {

PowerLaw fit_power_law(std::span<const double> x_in, std::span<const double> y_in) {
  if (x_in.size() != y_in.size()) throw std::invalid_argument("fit_power_law: x and y differ");
  PowerLaw l;
  l.exponent_error = NAN;
  l.points = static_cast<int>(x_in.size());
  const int n = l.points;
  if (n < 2) return l;
  std::vector<double> x(n), y(n);
  for (int i = 0; i < n; ++i) x[i] = std::log(x_in[i]), y[i] = std::log(y_in[i]);
  double mx = 0, my = 0;
  for (int i = 0; i < n; ++i) mx += x[i], my += y[i];
  mx /= n, my /= n;
  double sxx = 0, sxy = 0;
  for (int i = 0; i < n; ++i) sxx += (x[i] - mx) * (x[i] - mx), sxy += (x[i] - mx) * (y[i] - my);
  if (sxx <= 0) return l;
  l.exponent = sxy / sxx;
  l.log_prefactor = my - l.exponent * mx;
  if (n > 2) {
    double ssr = 0;
    for (int i = 0; i < n; ++i) ssr += std::pow(y[i] - l.log_prefactor - l.exponent * x[i], 2);
    l.exponent_error = std::sqrt(ssr / (n - 2) / sxx);
  }
  return l;
}

}  // namespace roughgas::analysis
