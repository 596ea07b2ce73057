#pragma once
/// @file input_error.hpp
/// Catching the InputError a bad input must raise (behaviors library only).

#include <gtest/gtest.h>

#include "robosched/behaviors/yaml_error.hpp"

namespace robosched::testing {

/// Runs `f`, expects an InputError and returns it (an empty one, after a failure, if none).
template <typename F>
InputError ExpectInputError(F f) {
  try {
    f();
  } catch (const InputError& e) {
    return e;
  }
  ADD_FAILURE() << "no InputError thrown";
  return InputError("", 0, "", "");
}

}  // namespace robosched::testing
