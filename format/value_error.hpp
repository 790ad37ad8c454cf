// Value(uncertainty) text by the PDG rounding rule (docs/statistics.md).
#pragma once

#include <string>

namespace roughgas::format {

// The rule is applied to the shortest decimal representation of the error (std::to_chars):
// its three leading digits 100-354 keep two significant digits, 355-949 one, 950-999 are
// rounded up to 1000 and keep two. The value is rounded (half away from zero, on its own
// shortest decimal representation) to the decimal place of the error's last digit.
// Parentheses notation: the error digits stand in the last places of the value,
// "1.92(6)", "1.413(24)"; when the error reaches the units digit it is written with the
// decimal point, "12.3(1.5)"; when its last digit is left of the decimal point it is written
// in full, "12300(600)". Negative values keep their sign (also "-0.0(4)").
//
// max_digits = 1 forces one significant digit (for fewer than ~10 replicas); 2 is the PDG rule.
// Special cases (explicit, documented texts):
//   value NaN or infinite           -> "n/a"
//   error NaN, infinite or negative -> value with 6 significant digits + " (error unavailable)"
//   error exactly zero              -> value with 6 significant digits + " (error 0)"
std::string pdg_text(double value, double error, int max_digits = 2);

// The same rounding, as separate strings (for tables that print "value +- error").
struct PdgParts {
  bool ok = false;     // false for the special cases above (value/error then as in pdg_text)
  std::string value;   // rounded value, e.g. "12.3"
  std::string error;   // rounded error, e.g. "1.5" (in the units of the value)
  int last_place = 0;  // decimal exponent of the last kept digit, e.g. -1
};
PdgParts pdg_parts(double value, double error, int max_digits = 2);

}  // namespace roughgas::format
