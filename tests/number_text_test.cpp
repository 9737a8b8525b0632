#include "supercav/number_text.hpp"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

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

TEST(NumberText, TextBecomesUtf8WithoutLosingWhatIsValid) {
  const std::string valid = "run \"é\" \\ ∆ 😀 \x01 tab\t";
  EXPECT_EQ(utf8_text(valid), valid);
  EXPECT_TRUE(is_utf8(valid));
  // A stray byte, a truncated sequence and an overlong encoding of '/' each become U+FFFD.
  EXPECT_EQ(utf8_text("bad\xffname"), "bad\xEF\xBF\xBDname");
  EXPECT_FALSE(is_utf8("bad\xffname"));
  EXPECT_FALSE(is_utf8("cut \xC3"));
  EXPECT_FALSE(is_utf8("\xC0\xAF"));
  EXPECT_TRUE(is_utf8(utf8_text("\xC0\xAF and \xC3")));
  EXPECT_EQ(utf8_text(""), "");
}

TEST(NumberText, JsonTextOfBytesThatAreNotUtf8) {
  const nlohmann::ordered_json value{{"name", "bad\xffname"}, {"n", 1}};
  EXPECT_EQ(json_text(value), "{\n  \"name\": \"bad\xEF\xBF\xBDname\",\n  \"n\": 1\n}");
}

}  // namespace
