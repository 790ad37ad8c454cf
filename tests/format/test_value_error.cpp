#include "format/value_error.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

using roughgas::format::pdg_parts;
using roughgas::format::pdg_text;

TEST(PdgFormat, StatisticsMdVectors) {
  EXPECT_EQ(pdg_text(1.9213, 0.0612), "1.92(6)");
  EXPECT_EQ(pdg_text(1.41333, 0.02412), "1.413(24)");
  EXPECT_EQ(pdg_text(1.0, 0.0354), "1.000(35)");  // 354: two digits
  EXPECT_EQ(pdg_text(1.0, 0.0355), "1.00(4)");    // 355: one digit
  EXPECT_EQ(pdg_text(1.0, 0.0949), "1.00(9)");
  EXPECT_EQ(pdg_text(1.0, 0.0951), "1.00(10)");  // 950-999: up to 1000, two digits
  EXPECT_EQ(pdg_text(1.0, 0.0996), "1.00(10)");
  EXPECT_EQ(pdg_text(0.827, 0.119), "0.83(12)");
  EXPECT_EQ(pdg_text(0.827, 0.367), "0.8(4)");
  EXPECT_EQ(pdg_text(12.34, 1.46), "12.3(1.5)");
  // docs/statistics.md lists 0.02 +- 0.35 -> 0.0(4), but 0.35 has leading digits 350, which its
  // own rule (100-354 -> two digits) gives as 0.02(35). The rule wins here; the listed text
  // is what one-digit mode gives.
  EXPECT_EQ(pdg_text(0.02, 0.35), "0.02(35)");
  EXPECT_EQ(pdg_text(0.02, 0.35, 1), "0.0(4)");
}

TEST(PdgFormat, NegativeValuesKeepTheirSign) {
  EXPECT_EQ(pdg_text(-1.9213, 0.0612), "-1.92(6)");
  EXPECT_EQ(pdg_text(-12.34, 1.46), "-12.3(1.5)");
  EXPECT_EQ(pdg_text(-0.02, 0.35, 1), "-0.0(4)");
}

TEST(PdgFormat, ShortestDecimalRepresentationDecides) {
  // 0.0355 is 0.035499999... in binary; the shortest decimal text says 355.
  EXPECT_EQ(pdg_text(2.0, 0.0355), "2.00(4)");
  // Value rounding is half away from zero on the decimal text (2.675 is 2.67499.. in binary).
  EXPECT_EQ(pdg_text(2.675, 0.05), "2.68(5)");
  EXPECT_EQ(pdg_text(2.0, 0.1), "2.00(10)");
  EXPECT_EQ(pdg_text(2.0, 1.0), "2.0(1.0)");
  EXPECT_EQ(pdg_text(9.96, 0.996), "10.0(1.0)");
}

TEST(PdgFormat, LargeErrors) {
  EXPECT_EQ(pdg_text(1234.5, 56.0), "1230(60)");
  EXPECT_EQ(pdg_text(1234.5, 23.0), "1235(23)");  // half away from zero
  EXPECT_EQ(pdg_text(12345.0, 560.0), "12300(600)");
  EXPECT_EQ(pdg_text(0.02, 350.0), "0(350)");
  EXPECT_EQ(pdg_text(3.0e6, 2.0e5), "3000000(200000)");
}

TEST(PdgFormat, SmallNumbers) {
  EXPECT_EQ(pdg_text(1.234e-5, 2.1e-7), "0.00001234(21)");
  EXPECT_EQ(pdg_text(0.0, 0.012), "0.000(12)");
}

TEST(PdgFormat, OneDigitMode) {
  EXPECT_EQ(pdg_text(1.41333, 0.02412, 1), "1.41(2)");
  EXPECT_EQ(pdg_text(1.9213, 0.0612, 1), "1.92(6)");
  EXPECT_EQ(pdg_text(1.0, 0.0951, 1), "1.0(1)");
  EXPECT_EQ(pdg_text(1.0, 0.0149, 1), "1.00(1)");
  EXPECT_EQ(pdg_text(1.0, 0.015, 1), "1.00(2)");
  EXPECT_EQ(pdg_text(12.34, 1.46, 1), "12(1)");
}

TEST(PdgFormat, SpecialCases) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  EXPECT_EQ(pdg_text(1.23456789, 0.0), "1.23457 (error 0)");
  EXPECT_EQ(pdg_text(1.23456789, nan), "1.23457 (error unavailable)");
  EXPECT_EQ(pdg_text(1.23456789, inf), "1.23457 (error unavailable)");
  EXPECT_EQ(pdg_text(1.23456789, -0.1), "1.23457 (error unavailable)");
  EXPECT_EQ(pdg_text(nan, 0.1), "n/a");
  EXPECT_EQ(pdg_text(inf, 0.1), "n/a");
  EXPECT_EQ(pdg_text(nan, nan), "n/a");
}

TEST(PdgFormat, Parts) {
  const auto p = pdg_parts(12.34, 1.46);
  EXPECT_TRUE(p.ok);
  EXPECT_EQ(p.value, "12.3");
  EXPECT_EQ(p.error, "1.5");
  EXPECT_EQ(p.last_place, -1);
  const auto q = pdg_parts(1.9213, 0.0612);
  EXPECT_EQ(q.value, "1.92");
  EXPECT_EQ(q.error, "0.06");
  EXPECT_FALSE(pdg_parts(1.0, 0.0).ok);
}
