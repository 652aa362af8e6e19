// A minimal JSON (RFC 8259) reader and writer, enough for sequence.json: objects, arrays, strings with
// escapes, numbers, booleans and null. Every parsed value remembers its exact source text, so unknown
// keys can be copied verbatim. Thread safety: JsonValue is a plain value; functions are stateless.
// Errors: ParseJson() returns InvalidArgument naming `name`, the line and the column of the problem.
#ifndef HEADTRACK_CORE_JSON_H_
#define HEADTRACK_CORE_JSON_H_

#include <string>
#include <utility>
#include <vector>

#include "absl/status/statusor.h"
#include "absl/strings/string_view.h"

namespace headtrack {

class JsonValue {
 public:
  enum class Type { kNull, kBool, kNumber, kString, kArray, kObject };
  using Member = std::pair<std::string, JsonValue>;

  JsonValue() = default;
  static JsonValue Null() { return JsonValue(); }
  static JsonValue Bool(bool b);
  static JsonValue Number(double n);
  static JsonValue String(std::string s);
  static JsonValue Array(std::vector<JsonValue> items);
  // Keys must be distinct; their order is kept.
  static JsonValue Object(std::vector<Member> members);

  Type type() const { return type_; }
  bool is_null() const { return type_ == Type::kNull; }
  bool is_bool() const { return type_ == Type::kBool; }
  bool is_number() const { return type_ == Type::kNumber; }
  bool is_string() const { return type_ == Type::kString; }
  bool is_array() const { return type_ == Type::kArray; }
  bool is_object() const { return type_ == Type::kObject; }

  // Accessors return false / 0 / empty for a value of another type.
  bool bool_value() const { return bool_; }
  double number_value() const { return number_; }
  const std::string& string_value() const { return string_; }
  const std::vector<JsonValue>& items() const { return items_; }
  const std::vector<Member>& members() const { return members_; }
  // The member named `key` of an object, or nullptr when absent (or when this is not an object).
  const JsonValue* Find(absl::string_view key) const;

  // The exact source text of a parsed value (without surrounding whitespace); for a value built in
  // code, the same as ToJson().
  std::string raw() const { return raw_.empty() ? ToJson() : raw_; }
  // Compact serialization; numbers are written so that they parse back to the same double.
  std::string ToJson() const;

 private:
  friend class JsonParser;
  Type type_ = Type::kNull;
  bool bool_ = false;
  double number_ = 0.0;
  std::string string_;
  std::vector<JsonValue> items_;
  std::vector<Member> members_;
  std::string raw_;
};

// Parses one JSON value filling all of `text` (surrounding whitespace allowed). Rejects duplicate
// object keys, nesting deeper than 64 levels, invalid escapes and non-finite numbers. `name` (usually
// a path) prefixes error messages.
absl::StatusOr<JsonValue> ParseJson(absl::string_view text, const std::string& name);

// `s` as a quoted JSON string literal, escaping quotes, backslashes and control characters.
std::string FormatJsonString(absl::string_view s);
// The shortest decimal form of a finite `v` that parses back to exactly `v` ("null" when not finite).
std::string FormatJsonNumber(double v);

}  // namespace headtrack

#endif  // HEADTRACK_CORE_JSON_H_
