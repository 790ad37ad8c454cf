#include "analysis/goodness_of_fit.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace roughgas::analysis {

namespace {
std::string g(double x, int significant) {
  char buf[48];
  std::snprintf(buf, sizeof buf, "%.*g", significant, x);
  return buf;
}
}  // namespace

std::optional<GoodnessOfFit> goodness_of_fit(const Summary& s, const std::string& alpha_key) {
  if (alpha_key != "alpha_omega" && alpha_key != "alpha_v") return std::nullopt;
  const auto it = s.fits.find(alpha_key.substr(6));
  if (it == s.fits.end() || !it->second.fit.converged || it->second.fit.ndf <= 0)
    return std::nullopt;
  const FitRecord& f = it->second.fit;
  GoodnessOfFit gf;
  gf.chi2_lambda = f.chi2_lambda;
  gf.ndf = f.ndf;
  gf.p = f.p_value_toys;
  gf.toys = f.toys.value_or(0);
  gf.x_max = std::max(std::abs(f.range.lo), std::abs(f.range.hi));
  if (!gf.p) {
    gf.p_text = "p: no toys";
  } else if (*gf.p == 0 && gf.toys > 0) {
    gf.p_text = "p < " + g(1.0 / gf.toys, 2);  // none of the toys fitted as badly
  } else {
    gf.p_text = "p = " + g(*gf.p, 2);
  }
  gf.text = "χ²_λ/ndf = " + g(f.chi2_lambda, 5) + "/" + std::to_string(f.ndf) + " = " +
            g(f.chi2_lambda / f.ndf, 3) + ", " + gf.p_text;
  if (gf.p && gf.toys > 0) gf.text += " (" + std::to_string(gf.toys) + " toys)";
  gf.rejected = gf.p && *gf.p < kRejectP;
  if (gf.rejected)
    gf.rejected_sentence =
        "the generalized normal does not describe the data at this "
        "precision (χ²_λ/ndf = " +
        g(f.chi2_lambda, 5) + "/" + std::to_string(f.ndf) +
        ", p < 0.01): α depends on the fit range (fitted over |x| ≤ " + g(gf.x_max, 3) + "σ).";
  return gf;
}

}  // namespace roughgas::analysis
