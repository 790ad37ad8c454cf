#pragma once
// A power law y = A x^b fitted by least squares in log-log (the scaling of an error with cost).
#include <span>

namespace roughgas::analysis {

struct PowerLaw {
  double exponent = 0;        // b
  double log_prefactor = 0;   // ln A
  double exponent_error = 0;  // standard error of b from the residuals; NaN below 3 points
  int points = 0;
};

// x and y of equal length, every value > 0. Fewer than 2 points or all x equal: exponent 0.
PowerLaw fit_power_law(std::span<const double> x, std::span<const double> y);

}  // namespace roughgas::analysis
