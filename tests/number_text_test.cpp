#include "supercav/number_text.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace {

using namespace supercav;

TEST(NumberText, TheDigitsThatTellTwoValuesApart) {
  EXPECT_EQ(distinguishing_digits(150.9631, 150.9634, 6), 7);
  EXPECT_EQ(distinguishing_digits(150.0, 226.0, 6), 6);
  EXPECT_EQ(distinguishing_digits(-1.0004, 1.0, 4), 5);  // magnitudes: the sign does not tell them apart
  EXPECT_EQ(distinguishing_digits(2.0, 2.0, 4), 17);
}

TEST(NumberText, AValueBeyondALimitAndTheLimitReadApart) {
  const auto texts = [](double value, double limit) {
    const LimitTexts t = limit_texts(value, limit);
    return t.value + " > " + t.limit;
  };
  EXPECT_EQ(texts(1.0004, 1.0), "1.0004 > 1");
  EXPECT_EQ(texts(-1.0004, 1.0), "-1.0004 > 1");
  EXPECT_EQ(texts(1.5, 0.012345), "1.5 > 0.012345");  // the limit keeps six digits
  EXPECT_EQ(texts(0.0123451, 0.012345), "0.0123451 > 0.012345");
  EXPECT_EQ(texts(std::nextafter(1.0, 2.0), 1.0), "1.0000000000000002 > 1");
}

}  // namespace
