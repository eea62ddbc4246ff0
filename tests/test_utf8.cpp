// The one UTF-8 check (exmo/io/utf8.hpp) behind the URDF reader and the server's request bodies.
#include <gtest/gtest.h>

#include <optional>
#include <string>
#include <vector>

#include "exmo/exmo.hpp"

namespace {

using exmo::first_invalid_utf8;

TEST(Utf8, WellFormedTextOfOneToFourBytesPasses) {
  EXPECT_EQ(first_invalid_utf8(""), std::nullopt);
  EXPECT_EQ(first_invalid_utf8("plain ASCII <robot/>\n"), std::nullopt);
  // ö, €, 🚜; the edges of each length: U+0080, U+07FF, U+0800, U+D7FF, U+E000, U+FFFF,
  // U+10000, U+10FFFF.
  for (const std::string& valid :
       std::vector<std::string>{"L\xC3\xB6sung", "\xE2\x82\xAC", "\xF0\x9F\x9A\x9C", "\xC2\x80",
                                "\xDF\xBF", "\xE0\xA0\x80", "\xED\x9F\xBF", "\xEE\x80\x80",
                                "\xEF\xBF\xBF", "\xF0\x90\x80\x80", "\xF4\x8F\xBF\xBF"}) {
    EXPECT_EQ(first_invalid_utf8(valid), std::nullopt) << testing::PrintToString(valid);
  }
}

TEST(Utf8, ANulByteIsUtf8TheCallersRefuseItThemselves) {
  EXPECT_EQ(first_invalid_utf8(std::string("a\0b", 3)), std::nullopt);
}

//! The offset first_invalid_utf8 finds in `bad` placed after "ab" and before "cd".
std::optional<std::size_t> found_in_text(const std::string& bad) {
  return first_invalid_utf8("ab" + bad + "cd");
}

TEST(Utf8, OverlongFormsAreRefusedAtTheirLeadByte) {
  // '/' in two, three and four bytes; the longest overlong of each length.
  for (const std::string& overlong :
       std::vector<std::string>{"\xC0\xAF", "\xC1\xBF", "\xE0\x80\xAF", "\xE0\x9F\xBF",
                                "\xF0\x80\x80\xAF", "\xF0\x8F\xBF\xBF"}) {
    EXPECT_EQ(found_in_text(overlong), 2u) << testing::PrintToString(overlong);
  }
}

TEST(Utf8, SurrogatesAndCodePointsPastU10FFFFAreRefused) {
  for (const std::string& bad :
       std::vector<std::string>{"\xED\xA0\x80", "\xED\xBF\xBF", "\xED\xA0\x80\xED\xB0\x80",
                                "\xF4\x90\x80\x80", "\xF5\x80\x80\x80", "\xFF", "\xFE"}) {
    EXPECT_EQ(found_in_text(bad), 2u) << testing::PrintToString(bad);
  }
}

TEST(Utf8, StrayAndMissingContinuationBytesAreRefused) {
  // A continuation byte without its lead; a lead followed by a space, by a NUL, by another lead.
  for (const std::string& bad :
       std::vector<std::string>{"\x80", "\xBF", "\xC3 ", std::string("\xC3\0", 2), "\xE2\x82 ",
                                "\xF0\x9F\x9A\xC3\xB6"}) {
    EXPECT_EQ(found_in_text(bad), 2u) << testing::PrintToString(bad);
  }
}

TEST(Utf8, ASequenceCutShortByTheEndIsRefusedAtItsLeadByte) {
  for (const std::string& cut :
       std::vector<std::string>{"\xC3", "\xE2", "\xE2\x82", "\xF0", "\xF0\x9F", "\xF0\x9F\x9A"}) {
    EXPECT_EQ(first_invalid_utf8("ab" + cut), 2u) << testing::PrintToString(cut);
  }
}

TEST(Utf8, TheFirstInvalidByteIsNamedAfterValidMultibyteText) {
  // ö (2 bytes) and € (3 bytes) before it: the offset counts bytes, not characters.
  EXPECT_EQ(first_invalid_utf8("\xC3\xB6\xE2\x82\xAC\xFF\xFF"), 5u);
}

}  // namespace
