#include "robosched/common/json_writer.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <iterator>
#include <type_traits>

namespace robosched {
namespace {

bool Contains(const std::vector<std::string>& names, const std::string& name) {
  return std::find(names.begin(), names.end(), name) != names.end();
}

/// The length of the valid UTF-8 sequence starting at s[i], or 0 when there is none.
std::size_t Utf8Length(std::string_view s, std::size_t i) {
  const auto at = [&](std::size_t k) { return static_cast<unsigned char>(s[k]); };
  const unsigned char c = at(i);
  std::size_t n = 0;
  unsigned char lo = 0x80, hi = 0xBF;  // the range of the second byte
  if (c >= 0xC2 && c <= 0xDF) {
    n = 2;
  } else if (c >= 0xE0 && c <= 0xEF) {
    n = 3;
    if (c == 0xE0) lo = 0xA0;  // no overlong forms
    if (c == 0xED) hi = 0x9F;  // no UTF-16 surrogates
  } else if (c >= 0xF0 && c <= 0xF4) {
    n = 4;
    if (c == 0xF0) lo = 0x90;  // no overlong forms
    if (c == 0xF4) hi = 0x8F;  // nothing above U+10FFFF
  } else {
    return 0;
  }
  if (i + n > s.size() || at(i + 1) < lo || at(i + 1) > hi) return 0;
  for (std::size_t k = 2; k < n; ++k) {
    if (at(i + k) < 0x80 || at(i + k) > 0xBF) return 0;
  }
  return n;
}

void AppendString(std::string& out, std::string_view s) {
  out += '"';
  for (std::size_t i = 0; i < s.size();) {
    const char c = s[i];
    const auto u = static_cast<unsigned char>(c);
    if (u >= 0x80) {
      const std::size_t n = Utf8Length(s, i);
      if (n == 0) {
        out += "\\ufffd";
        ++i;
      } else {
        out.append(s.substr(i, n));
        i += n;
      }
      continue;
    }
    ++i;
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
        if (u < 0x20) {
          fmt::format_to(std::back_inserter(out), "\\u{:04x}", static_cast<unsigned>(u));
        } else {
          out += c;
        }
    }
  }
  out += '"';
}

/// Integer nanoseconds as seconds with nine decimals, exact for the whole int64 range.
template <typename Int>
void AppendNanoseconds(std::string& out, Int ns) {
  const bool negative = ns < 0;
  std::uint64_t mag = 0;
  if constexpr (std::is_signed_v<Int>) {
    mag = negative ? static_cast<std::uint64_t>(-(ns + 1)) + 1 : static_cast<std::uint64_t>(ns);
  } else {
    mag = ns;
  }
  fmt::format_to(std::back_inserter(out), "{}{}.{:09d}", negative ? "-" : "", mag / 1000000000ULL,
                 mag % 1000000000ULL);
}

/// An integer as written: a count of nanoseconds as seconds, otherwise as it is.
template <typename Int>
void AppendInteger(std::string& out, Int v, bool nanoseconds) {
  if (nanoseconds) {
    AppendNanoseconds(out, v);
  } else {
    fmt::format_to(std::back_inserter(out), "{}", v);
  }
}

class Writer {
 public:
  Writer(const JsonLayout& layout, std::string& out) : layout_(layout), out_(out) {}

  void Top(const Json& doc) {
    if (!layout_.break_top_level || !doc.is_object() || doc.empty()) {
      Value(doc, false);
    } else {
      out_ += "{";
      bool first = true;
      for (const auto& [key, value] : doc.items()) {
        out_ += first ? "\n  " : ",\n  ";
        first = false;
        AppendString(out_, key);
        out_ += ": ";
        if (value.is_array() && Contains(layout_.broken_arrays, key)) {
          BrokenArray(value, Contains(layout_.nanosecond_members, key));
        } else {
          Value(value, Contains(layout_.nanosecond_members, key));
        }
      }
      out_ += "\n}";
    }
    out_ += '\n';
  }

 private:
  void BrokenArray(const Json& array, bool nanoseconds) {
    if (array.empty()) {
      out_ += layout_.open_empty_arrays ? "[\n  ]" : "[]";
      return;
    }
    out_ += "[";
    bool first = true;
    for (const auto& e : array) {
      out_ += first ? "\n    " : ",\n    ";
      first = false;
      Value(e, nanoseconds);
    }
    out_ += "\n  ]";
  }

  void Value(const Json& v, bool nanoseconds) {
    switch (v.type()) {
      case Json::value_t::object: {
        out_ += '{';
        bool first = true;
        for (const auto& [key, value] : v.items()) {
          if (!first) out_ += ", ";
          first = false;
          AppendString(out_, key);
          out_ += ": ";
          Value(value, Contains(layout_.nanosecond_members, key));
        }
        out_ += '}';
        break;
      }
      case Json::value_t::array: {
        out_ += '[';
        bool first = true;
        for (const auto& e : v) {
          if (!first) out_ += ", ";
          first = false;
          Value(e, nanoseconds);
        }
        out_ += ']';
        break;
      }
      case Json::value_t::string:
        AppendString(out_, v.get_ref<const Json::string_t&>());
        break;
      case Json::value_t::boolean:
        out_ += v.get<bool>() ? "true" : "false";
        break;
      case Json::value_t::number_integer:
        AppendInteger(out_, v.get<std::int64_t>(), nanoseconds);
        break;
      case Json::value_t::number_unsigned:
        AppendInteger(out_, v.get<std::uint64_t>(), nanoseconds);
        break;
      case Json::value_t::number_float: {
        const double d = v.get<double>();
        if (!std::isfinite(d)) {
          out_ += "null";
        } else if (layout_.decimals < 0) {
          fmt::format_to(std::back_inserter(out_), "{}", d);
        } else {
          fmt::format_to(std::back_inserter(out_), "{:.{}f}", d, layout_.decimals);
        }
        break;
      }
      case Json::value_t::null:
      case Json::value_t::discarded:
      case Json::value_t::binary:
        out_ += "null";
        break;
    }
  }

  const JsonLayout& layout_;
  std::string& out_;
};

}  // namespace

std::string WriteJson(const Json& doc, const JsonLayout& layout) {
  std::string out;
  Writer(layout, out).Top(doc);
  return out;
}

std::string JsonString(std::string_view s) {
  std::string out;
  out.reserve(s.size() + 2);
  AppendString(out, s);
  return out;
}

}  // namespace robosched
