#include "robosched/behaviors/yaml_error.hpp"

#include <fmt/format.h>

#include "robosched/behaviors/input_limits.hpp"

namespace robosched {
namespace {

/// A field path is built from the file's own keys: cut a long one like any quoted value.
constexpr std::size_t kMaxFieldChars = 2 * input::kMaxQuotedChars;
/// A last guard for a message that quotes a value without input::Quote.
constexpr std::size_t kMaxWhatChars = 1000;

std::string Message(const std::string& file, int line, const std::string& field,
                    const std::string& what) {
  const std::string f = input::Clip(field, kMaxFieldChars);
  const std::string w = what.size() > kMaxWhatChars ? input::Clip(what, kMaxWhatChars) : what;
  return line > 0 ? fmt::format("{}:{}: field '{}': {}", file, line, f, w)
                  : fmt::format("{}: field '{}': {}", file, f, w);
}

}  // namespace

InputError::InputError(const std::string& file, int line, const std::string& field,
                       const std::string& what)
    : std::runtime_error(Message(file, line, field, what)),
      file_(file),
      line_(line),
      field_(field) {}

}  // namespace robosched
