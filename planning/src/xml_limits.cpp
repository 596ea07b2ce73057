#include "robosched/planning/xml_limits.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cstring>

#include "robosched/behaviors/input_limits.hpp"
#include "robosched/behaviors/yaml_error.hpp"

namespace robosched::planning {
namespace {

int LineAt(std::string_view text, std::size_t pos) {
  return 1 + static_cast<int>(
                 std::count(text.begin(), text.begin() + static_cast<std::ptrdiff_t>(pos), '\n'));
}

/// Position just after the first `end` at or after `from`, or npos.
std::size_t After(std::string_view text, std::size_t from, std::string_view end) {
  const std::size_t p = text.find(end, from);
  return p == std::string_view::npos ? p : p + end.size();
}

/// Position just after the '>' closing markup that starts at `from`, skipping quoted attribute
/// values and, with `subset` (a <!DOCTYPE ...>), an internal subset in brackets; npos when
/// unterminated.
std::size_t MarkupEnd(std::string_view text, std::size_t from, bool subset) {
  int brackets = 0;
  char quote = 0;
  for (std::size_t i = from; i < text.size(); ++i) {
    const char c = text[i];
    if (quote != 0) {
      if (c == quote) quote = 0;
    } else if (c == '"' || c == '\'') {
      quote = c;
    } else if (subset && c == '[') {
      ++brackets;
    } else if (subset && c == ']') {
      --brackets;
    } else if (c == '>' && brackets <= 0) {
      return i + 1;
    }
  }
  return std::string_view::npos;
}

std::string_view ElementName(std::string_view text, std::size_t from) {
  std::size_t e = from;
  while (e < text.size() && std::strchr(" \t\r\n/>", text[e]) == nullptr) ++e;
  return text.substr(from, e - from);
}

}  // namespace

void CheckXmlLimits(std::string_view xml, const std::string& source, const XmlLimits& limits) {
  if (xml.size() > limits.max_file_bytes) {
    throw RobotModelError(fmt::format("{}: {} bytes, more than the {} limit of {} bytes ({} MiB)",
                                      source, xml.size(), limits.kind, limits.max_file_bytes,
                                      limits.max_file_bytes / (1024 * 1024)));
  }
  int depth = 0;
  std::size_t pos = 0;
  while (pos < xml.size()) {
    const void* lt = std::memchr(xml.data() + pos, '<', xml.size() - pos);
    if (lt == nullptr) break;
    const std::size_t at = static_cast<std::size_t>(static_cast<const char*>(lt) - xml.data());
    const std::string_view rest = xml.substr(at);
    std::size_t next = std::string_view::npos;
    if (rest.starts_with("<?")) {
      next = After(xml, at + 2, "?>");
    } else if (rest.starts_with("<!--")) {
      next = After(xml, at + 4, "-->");
    } else if (rest.starts_with("<![CDATA[")) {
      next = After(xml, at + 9, "]]>");
    } else if (rest.starts_with("<!")) {
      next = MarkupEnd(xml, at + 2, true);
    } else if (rest.starts_with("</")) {
      next = MarkupEnd(xml, at + 2, false);
      if (depth > 0) --depth;
    } else {
      next = MarkupEnd(xml, at + 1, false);
      const bool self_closing = next != std::string_view::npos && next >= 2 && xml[next - 2] == '/';
      if (!self_closing && ++depth > limits.max_depth) {
        throw RobotModelError(
            fmt::format("{}:{}: element <{}> is nested {} deep, more than the {} limit of {} "
                        "levels",
                        source, LineAt(xml, at), input::Clip(ElementName(xml, at + 1)), depth,
                        limits.kind, limits.max_depth));
      }
    }
    if (next == std::string_view::npos) break;  // Unterminated: the parser says where.
    pos = next;
  }
}

std::string ReadXmlFile(const std::string& path, const XmlLimits& limits) {
  std::string text;
  try {
    text = input::ReadTextFile(path, input::TextLimits{limits.max_file_bytes, 0, limits.kind});
  } catch (const InputError& e) {
    throw RobotModelError(e.what());
  }
  CheckXmlLimits(text, path, limits);
  return text;
}

}  // namespace robosched::planning
