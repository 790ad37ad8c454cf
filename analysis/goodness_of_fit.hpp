#pragma once
// The goodness of fit of the generalized-normal fit a fitted exponent comes from, in words:
// every place that shows alpha_omega or alpha_v shows it beside (report.md, results.tex, the
// console line, sweep tables). With millions of events the model may be rejected, and then
// alpha is a descriptor that depends on the fit range, not a parameter of the data.
#include <optional>
#include <string>

#include "analysis/summary.hpp"

namespace roughgas::analysis {

// The windows of the fit-range scan (fits.*.alpha_vs_range) and of its systematic, in words
// (fitting::fit_range_windows).
inline constexpr const char* kFitRangeWindows = "|x| ≤ 2, 3, 4, 5, 6σ and the full range";

// Below this toy p-value the report says the generalized normal does not describe the data.
inline constexpr double kRejectP = 0.01;

struct GoodnessOfFit {
  double chi2_lambda = 0;
  int ndf = 0;
  std::optional<double> p;  // toy Monte Carlo p-value; absent without toys
  int toys = 0;
  double x_max = 0;       // the fit's range, |x| <= x_max sigma
  std::string text;       // plain text: "χ²_λ/ndf = 11979/197 = 60.8, p < 0.001 (1000 toys)"
  std::string p_text;     // "p < 0.001", "p = 0.42" or "p: no toys"
  bool rejected = false;  // p < kRejectP
  // Plain text, empty unless rejected: "the generalized normal does not describe the data at
  // this precision (χ²_λ/ndf = …, p < 0.01): α depends on the fit range (fitted over |x| ≤ 8σ)."
  std::string rejected_sentence;
};

// Of the likelihood fit behind `alpha_key` ("alpha_omega", "alpha_v"); nullopt for another key
// or when that fit did not converge.
std::optional<GoodnessOfFit> goodness_of_fit(const Summary& summary, const std::string& alpha_key);

}  // namespace roughgas::analysis
