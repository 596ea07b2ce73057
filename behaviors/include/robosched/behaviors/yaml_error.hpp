#pragma once
/// @file yaml_error.hpp
/// Errors in user files carry the file, line and field that is wrong.

#include <stdexcept>
#include <string>

namespace robosched {

/// Bad user input in a file: "FILE:LINE: field 'F': what was expected".
class InputError : public std::runtime_error {
 public:
  InputError(const std::string& file, int line, const std::string& field, const std::string& what);
  const std::string& file() const { return file_; }
  int line() const { return line_; }
  const std::string& field() const { return field_; }

 private:
  std::string file_;
  int line_;
  std::string field_;
};

}  // namespace robosched
