#include "core/json.h"

#include <string>

#include "gtest/gtest.h"
#include "tests/core/io_test_util.h"

namespace headtrack {
namespace {

using io_test::StatusIs;

TEST(JsonParser, ReadsScalarsArraysAndNestedObjects) {
  absl::StatusOr<JsonValue> v =
      ParseJson(R"( {"a": 1.5, "b": [true, false, null, -2e3], "c": {"d": "x"}, "e": 0} )", "t.json");
  ASSERT_TRUE(v.ok()) << v.status();
  ASSERT_TRUE(v->is_object());
  ASSERT_EQ(v->members().size(), 4u);
  EXPECT_EQ(v->members()[0].first, "a");
  EXPECT_DOUBLE_EQ(v->Find("a")->number_value(), 1.5);
  const JsonValue* b = v->Find("b");
  ASSERT_TRUE(b != nullptr && b->is_array());
  ASSERT_EQ(b->items().size(), 4u);
  EXPECT_TRUE(b->items()[0].bool_value());
  EXPECT_FALSE(b->items()[1].bool_value());
  EXPECT_TRUE(b->items()[2].is_null());
  EXPECT_DOUBLE_EQ(b->items()[3].number_value(), -2000.0);
  EXPECT_EQ(v->Find("c")->Find("d")->string_value(), "x");
  EXPECT_DOUBLE_EQ(v->Find("e")->number_value(), 0.0);
  EXPECT_EQ(v->Find("missing"), nullptr);
}

TEST(JsonParser, DecodesEscapesIncludingSurrogatePairsToUtf8) {
  absl::StatusOr<JsonValue> v = ParseJson(R"("q\"b\\s\/n\nt\tu\u00e9g\ud83d\ude00")", "t.json");
  ASSERT_TRUE(v.ok()) << v.status();
  EXPECT_EQ(v->string_value(), "q\"b\\s/n\nt\tu\xC3\xA9g\xF0\x9F\x98\x80");
}

TEST(JsonParser, KeepsTheExactSourceTextOfEachValue) {
  const std::string nested = "{ \"k\" : [1, 2.50,\n {\"z\": null}] }";
  absl::StatusOr<JsonValue> v = ParseJson("{\"outer\": " + nested + " , \"n\": 1.50}", "t.json");
  ASSERT_TRUE(v.ok()) << v.status();
  EXPECT_EQ(v->Find("outer")->raw(), nested);
  EXPECT_EQ(v->Find("n")->raw(), "1.50");
}

TEST(JsonParser, RejectsMalformedTextNamingTheFileLineAndColumn) {
  const struct {
    const char* text;
    const char* expected;
  } cases[] = {
      {"", "line 1 column 1"},
      {"{\"a\": 1,}", "expected a quoted key"},
      {"{\"a\": 1} x", "unexpected text"},
      {"[1, 2", "expected ',' or ']'"},
      {"\"abc", "unterminated string"},
      {"{\"a\": 1, \"a\": 2}", "duplicate key"},
      {"01", "unexpected text"},
      {"1.", "digits must follow"},
      {"-", "malformed number"},
      {"1e999", "out of range"},
      {"\"\\x\"", "invalid escape"},
      {"\"\\ud800\"", "unpaired surrogate"},
      {"\"\\udc00\"", "unpaired surrogate"},
      {"\"tab\there\"", "control character"},
      {"tru", "expected a value"},
      {"{\"a\"\n\n  1}", "line 3 column 3"},
      {"NaN", "expected a value"},
  };
  for (const auto& c : cases) {
    EXPECT_TRUE(StatusIs(ParseJson(c.text, "bad.json").status(), absl::StatusCode::kInvalidArgument,
                         {"bad.json", c.expected}))
        << "input: " << c.text;
  }
}

TEST(JsonParser, RejectsNestingDeeperThanTheLimit) {
  const std::string deep = std::string(200, '[') + std::string(200, ']');
  EXPECT_TRUE(StatusIs(ParseJson(deep, "deep.json").status(), absl::StatusCode::kInvalidArgument,
                       {"deep.json", "too deep"}));
  const std::string fine = std::string(20, '[') + std::string(20, ']');
  EXPECT_TRUE(ParseJson(fine, "fine.json").ok());
}

TEST(JsonWriter, EscapesStringsSoThatTheyParseBack) {
  const std::string s = std::string("a\"b\\c\n\x01\x1f ") + "\xC3\xA9";
  const std::string quoted = FormatJsonString(s);
  EXPECT_EQ(quoted, "\"a\\\"b\\\\c\\n\\u0001\\u001f \xC3\xA9\"");
  absl::StatusOr<JsonValue> back = ParseJson(quoted, "q");
  ASSERT_TRUE(back.ok()) << back.status();
  EXPECT_EQ(back->string_value(), s);
}

TEST(JsonWriter, WritesTheShortestNumberThatRoundTrips) {
  EXPECT_EQ(FormatJsonNumber(32.0), "32");
  EXPECT_EQ(FormatJsonNumber(30.0), "30");
  EXPECT_EQ(FormatJsonNumber(320.0), "320");
  EXPECT_EQ(FormatJsonNumber(-100000.0), "-100000");
  EXPECT_EQ(FormatJsonNumber(575.816), "575.816");
  EXPECT_EQ(FormatJsonNumber(1e20), "1e+20");
  EXPECT_EQ(FormatJsonNumber(55.4), "55.4");
  EXPECT_EQ(FormatJsonNumber(0.001), "0.001");
  EXPECT_EQ(FormatJsonNumber(-1.5), "-1.5");
  EXPECT_EQ(FormatJsonNumber(std::nan("")), "null");
  for (double v : {0.1, 1.0 / 3.0, 575.816, 1e-300, 6.02214076e23, 12345.5, -0.0}) {
    absl::StatusOr<JsonValue> back = ParseJson(FormatJsonNumber(v), "n");
    ASSERT_TRUE(back.ok()) << back.status();
    EXPECT_EQ(back->number_value(), v);
  }
}

TEST(JsonWriter, SerializesBuiltValuesCompactly) {
  const JsonValue v = JsonValue::Object({{"a", JsonValue::Array({JsonValue::Number(1), JsonValue::Null()})},
                                         {"b", JsonValue::String("x\"")},
                                         {"c", JsonValue::Bool(true)}});
  EXPECT_EQ(v.ToJson(), R"({"a":[1,null],"b":"x\"","c":true})");
  EXPECT_EQ(v.raw(), v.ToJson());
}

}  // namespace
}  // namespace headtrack
