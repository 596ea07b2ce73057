#pragma once
/// @file json_writer.hpp
/// The one JSON writer of every robosched report (run --format json, the validation report,
/// robot --format json, the generalization quality report).
///
/// A report is built as a `Json` document (nlohmann::ordered_json: members keep the order they
/// were added in) and written by `WriteJson` in the layout the report describes with a
/// `JsonLayout`:
///
/// - Separators are ", " between elements and ": " after a member's name; the document ends with
///   "\n".
/// - Integers are written as integers. Floating values are written with `decimals` fixed
///   decimals, or with the shortest text that reads back as the same double (0.1, 3, 1e-05) when
///   `decimals` is negative. NaN and infinities have no JSON form: they are written as `null`.
/// - Members named in `nanosecond_members` hold integer nanoseconds (the simulated clock) and are
///   written as seconds with nine decimals, exactly (8000000001 -> 8.000000001), however large.
/// - With `break_top_level`, the top-level object puts each member on its own line, indented by
///   two spaces, and the closing brace on a line of its own. The arrays of the top-level members
///   named in `broken_arrays` put each element on its own line, indented by four spaces, and the
///   closing bracket on a line indented by two; an empty one is "[]", or "[\n  ]" with
///   `open_empty_arrays`. Everything else is written on one line.
/// - Strings are quoted per RFC 8259: `"` and `\` are escaped, and so are control characters
///   (\n, \t, others as \u00XX). Valid UTF-8 (non-ASCII included) is written unchanged; a byte
///   that is not part of a valid UTF-8 sequence is written as \ufffd (the replacement character),
///   so the output is always valid JSON.
///
/// Example: {"a": 1, "b": [0.5]} with decimals 3 is `{"a": 1, "b": [0.500]}`.

#include <nlohmann/json.hpp>
#include <string>
#include <string_view>
#include <vector>

namespace robosched {

/// A report's document: members keep their insertion order.
using Json = nlohmann::ordered_json;

/// How `WriteJson` lays a document out (see the file comment).
struct JsonLayout {
  int decimals = -1;  ///< Fixed decimals of floating values; negative: shortest round-trip text.
  std::vector<std::string> nanosecond_members;  ///< Integer nanoseconds, written as seconds.
  bool break_top_level = false;                 ///< Each top-level member on its own line.
  std::vector<std::string> broken_arrays;       ///< Top-level arrays with one element per line.
  bool open_empty_arrays = false;               ///< An empty broken array is "[\n  ]", not "[]".
};

/// `doc` as JSON text in `layout`, ending with "\n".
std::string WriteJson(const Json& doc, const JsonLayout& layout);

/// `s` as a quoted JSON string (RFC 8259 escapes, invalid UTF-8 replaced; see the file comment).
std::string JsonString(std::string_view s);

}  // namespace robosched
