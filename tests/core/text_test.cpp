#include "reasonnavi/core/text.hpp"

#include <gtest/gtest.h>

#include <cstdlib>
#include <limits>
#include <vector>

namespace reasonnavi {
namespace {

TEST(Text, ToLowerChangesAsciiLettersOnly) {
  EXPECT_EQ(ToLower("Living ROOM 2"), "living room 2");
  EXPECT_EQ(ToLower("K\xC3\x9C"
                    "CHE"),
            "k\xC3\x9C"
            "che");  // UTF-8 bytes kept.
  EXPECT_EQ(ToLower(""), "");
}

TEST(Text, JsonQuoteEscapesQuotesBackslashesAndControls) {
  EXPECT_EQ(JsonQuote(R"(say "hi" \ bye)"), R"("say \"hi\" \\ bye")");
  EXPECT_EQ(JsonQuote("a\nb\tc\rd"), R"("a\nb\tc\rd")");
  EXPECT_EQ(JsonQuote(std::string_view("\x01\x1f", 2)), R"("\u0001\u001f")");
  EXPECT_EQ(JsonQuote("caf\xC3\xA9"), "\"caf\xC3\xA9\"");
}

TEST(Text, JsonNumberIsShortestRoundTripAndNullForNonFinite) {
  EXPECT_EQ(JsonNumber(0.05), "0.05");
  EXPECT_EQ(JsonNumber(-3.0), "-3");
  EXPECT_EQ(JsonNumber(std::numeric_limits<double>::quiet_NaN()), "null");
  EXPECT_EQ(JsonNumber(std::numeric_limits<double>::infinity()), "null");
  for (const double v : {0.1 + 0.2, 1.0 / 3.0, 6.02214076e23, -1e-300, 123456789.125}) {
    EXPECT_EQ(std::strtod(JsonNumber(v).c_str(), nullptr), v) << JsonNumber(v);
  }
}

TEST(Text, ToHexIsLowerCaseTwoDigitsAByte) {
  const std::vector<std::uint8_t> bytes = {0x00, 0x0f, 0xa0, 0xff};
  EXPECT_EQ(ToHex(bytes), "000fa0ff");
  EXPECT_EQ(ToHex({}), "");
}

}  // namespace
}  // namespace reasonnavi
