// The one JSON writer (robosched/common/json_writer.hpp): layout, numbers and RFC 8259 strings.

#include "robosched/common/json_writer.hpp"

#include <gtest/gtest.h>

#include <cstdint>
#include <limits>
#include <string>

namespace robosched {
namespace {

std::string Inline(const Json& doc, int decimals = -1) {
  JsonLayout l;
  l.decimals = decimals;
  return WriteJson(doc, l);
}

TEST(JsonWriter, EscapesQuotesBackslashesAndControlCharacters) {
  EXPECT_EQ(JsonString("a\"b\\c"), "\"a\\\"b\\\\c\"");
  EXPECT_EQ(JsonString("line\nnext\ttab"), "\"line\\nnext\\ttab\"");
  EXPECT_EQ(JsonString(std::string("\x01\r\x1f", 3)), "\"\\u0001\\u000d\\u001f\"");
  EXPECT_EQ(JsonString(std::string("nul\0end", 7)), "\"nul\\u0000end\"");
  EXPECT_EQ(JsonString("\x7f/"), "\"\x7f/\"");  // DEL and '/' need no escape
}

TEST(JsonWriter, KeepsUtf8AndReplacesInvalidBytes) {
  const std::string text = "gr\xc3\xbc\xc3\x9f \xe2\x86\x92 \xf0\x9f\xa4\x96";  // grüß → 🤖
  EXPECT_EQ(JsonString(text), std::string(1, '"').append(text).append(1, '"'));
  EXPECT_EQ(JsonString("a\xff"
                       "b"),
            "\"a\\ufffdb\"");                                          // not UTF-8 at all
  EXPECT_EQ(JsonString("\xc3"), "\"\\ufffd\"");                        // truncated sequence
  EXPECT_EQ(JsonString("\xc0\xaf"), "\"\\ufffd\\ufffd\"");             // overlong '/'
  EXPECT_EQ(JsonString("\xed\xa0\x80"), "\"\\ufffd\\ufffd\\ufffd\"");  // a UTF-16 surrogate
  // Whatever the bytes, the output parses and reads back valid text.
  const std::string messy = std::string("x\"\\\n\x02\xe2\x82", 7) + "\xc3\xa9";
  const Json back = Json::parse(WriteJson(Json{{"s", messy}}, JsonLayout{}));
  const std::string fffd = "\xef\xbf\xbd";  // U+FFFD in UTF-8: once for each stray byte
  EXPECT_EQ(back["s"].get<std::string>(), std::string("x\"\\\n\x02") + fffd + fffd + "\xc3\xa9");
}

TEST(JsonWriter, NumbersFollowTheLayout) {
  const Json doc = {{"i", -3},       {"u", std::uint64_t{18446744073709551615ULL}},
                    {"d", 0.1},      {"whole", 3.0},
                    {"small", 1e-5}, {"t", true},
                    {"n", nullptr}};
  EXPECT_EQ(Inline(doc),
            "{\"i\": -3, \"u\": 18446744073709551615, \"d\": 0.1, \"whole\": 3, \"small\": 1e-05, "
            "\"t\": true, \"n\": null}\n");
  EXPECT_EQ(Inline(doc, 6),
            "{\"i\": -3, \"u\": 18446744073709551615, \"d\": 0.100000, \"whole\": 3.000000, "
            "\"small\": 0.000010, \"t\": true, \"n\": null}\n");
  EXPECT_EQ(Inline(Json::array({2.5, -0.26}), 1), "[2.5, -0.3]\n");
}

TEST(JsonWriter, NonFiniteValuesAreNull) {
  const double inf = std::numeric_limits<double>::infinity();
  const Json doc = {std::numeric_limits<double>::quiet_NaN(), inf, -inf};
  EXPECT_EQ(Inline(doc), "[null, null, null]\n");
  EXPECT_EQ(Inline(doc, 9), "[null, null, null]\n");
  EXPECT_TRUE(Json::parse(Inline(doc, 3)).is_array());
}

TEST(JsonWriter, NanosecondMembersAreExactSeconds) {
  JsonLayout l;
  l.decimals = 9;
  l.nanosecond_members = {"t_s"};
  const std::int64_t big = std::numeric_limits<std::int64_t>::max();
  const std::int64_t low = std::numeric_limits<std::int64_t>::min();
  const Json doc = {{"t_s", 8000000001LL},
                    {"n", 8000000001LL},
                    {"xs", Json::array({Json{{"t_s", -1500000000LL}}, Json{{"t_s", big}}})},
                    {"lo", Json{{"t_s", low}}},
                    {"mean_s", 2.5}};
  EXPECT_EQ(WriteJson(doc, l),
            "{\"t_s\": 8.000000001, \"n\": 8000000001, \"xs\": [{\"t_s\": -1.500000000}, "
            "{\"t_s\": 9223372036.854775807}], \"lo\": {\"t_s\": -9223372036.854775808}, "
            "\"mean_s\": 2.500000000}\n");
  // 1e7 s (the default time limit) in nanoseconds: exact, where 1e16 * 1e-9 as a double is not.
  EXPECT_EQ(WriteJson(Json{{"t_s", 10000000000000001LL}}, l), "{\"t_s\": 10000000.000000001}\n");
}

TEST(JsonWriter, BreaksTheTopLevelAndNamedArrays) {
  JsonLayout l;
  l.break_top_level = true;
  l.broken_arrays = {"rows", "none"};
  const Json doc = {{"ok", true},
                    {"rows", Json::array({Json{{"a", 1}}, Json{{"a", 2}}})},
                    {"inline", Json::array({Json{{"b", 1}}, Json{{"b", 2}}})},
                    {"none", Json::array()},
                    {"names", {"x", "y"}}};
  const std::string expected =
      "{\n"
      "  \"ok\": true,\n"
      "  \"rows\": [\n"
      "    {\"a\": 1},\n"
      "    {\"a\": 2}\n"
      "  ],\n"
      "  \"inline\": [{\"b\": 1}, {\"b\": 2}],\n"
      "  \"none\": [],\n"
      "  \"names\": [\"x\", \"y\"]\n"
      "}\n";
  EXPECT_EQ(WriteJson(doc, l), expected);
  l.open_empty_arrays = true;
  const std::string open = WriteJson(doc, l);
  EXPECT_NE(open.find("  \"none\": [\n  ],\n"), std::string::npos) << open;
  EXPECT_EQ(Json::parse(open), Json::parse(expected));
  EXPECT_EQ(WriteJson(Json::object(), l), "{}\n");
}

TEST(JsonWriter, KeepsMemberOrderAndReadsBack) {
  const Json doc = {{"zeta", 1}, {"alpha", "q\"uote, comma"}, {"mid", {1, 2, 3}}};
  const std::string text = Inline(doc);
  EXPECT_EQ(text, "{\"zeta\": 1, \"alpha\": \"q\\\"uote, comma\", \"mid\": [1, 2, 3]}\n");
  EXPECT_EQ(Json::parse(text), doc);
}

}  // namespace
}  // namespace robosched
