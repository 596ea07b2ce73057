#include "robosched/behaviors/yaml_error.hpp"

#include <fmt/format.h>

namespace robosched {

InputError::InputError(const std::string& file, int line, const std::string& field,
                       const std::string& what)
    : std::runtime_error(line > 0 ? fmt::format("{}:{}: field '{}': {}", file, line, field, what)
                                  : fmt::format("{}: field '{}': {}", file, field, what)),
      file_(file),
      line_(line),
      field_(field) {}

}  // namespace robosched
