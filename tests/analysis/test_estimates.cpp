// The quoting rules every number of roughgas follows (analysis/estimates.hpp).
#include <gtest/gtest.h>

#include "analysis/estimates.hpp"

namespace {

using namespace roughgas::analysis;

// Below 10 independent replicas the standard error is itself uncertain by more than 24 %
// (1/sqrt(2(n-1)) at n = 9 is 0.25), so one digit; from 10 on, two.
TEST(ErrorDigits, OneDigitBelowTenReplicasTwoFromTen) {
  EXPECT_EQ(error_digits(1), 1);
  EXPECT_EQ(error_digits(9), 1);
  EXPECT_EQ(error_digits(10), 2);
  EXPECT_EQ(error_digits(1000), 2);
}

TEST(TextWithSystematic, TheSecondBracketHasTheDigitsOfTheFirst) {
  EXPECT_EQ(text_with_systematic(1.5351, 0.0021, 0.092, 1), "1.535(2)(92)");
  EXPECT_EQ(text_with_systematic(1.5351, 0.0021, 0.0004, 1), "1.535(2)(0)");
  // An error with a decimal point in its bracket: the systematic keeps it too.
  EXPECT_EQ(text_with_systematic(12.34, 1.47, 0.73, 2), "12.3(1.5)(0.7)");
  EXPECT_EQ(text_with_systematic(1.0, NAN, 0.1, 2), "");
  EXPECT_EQ(text_with_systematic(1.0, 0.1, -1.0, 2), "");
}

}  // namespace
