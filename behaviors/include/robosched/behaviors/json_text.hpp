#pragma once
/// @file json_text.hpp
/// The one JSON string quoting every robosched report uses (RFC 8259 escapes).

#include <fmt/format.h>

#include <string>

namespace robosched {

/// `s` as a quoted JSON string: quotes, backslashes and control characters escaped.
inline std::string JsonString(const std::string& s) {
  std::string out = "\"";
  for (const char c : s) {
    switch (c) {
      case '"':
        out += "\\\"";
        break;
      case '\\':
        out += "\\\\";
        break;
      case '\n':
        out += "\\n";
        break;
      case '\t':
        out += "\\t";
        break;
      default:
        if (static_cast<unsigned char>(c) < 0x20) {
          out += fmt::format("\\u{:04x}", static_cast<unsigned>(c));
        } else {
          out += c;
        }
    }
  }
  return out + "\"";
}

}  // namespace robosched
