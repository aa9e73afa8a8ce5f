// Helpers for tests of bad input.
#pragma once
#include <functional>
#include <string>

#include "core/errors.hpp"

namespace medmesh::testing {

/// The message of the InputError thrown by `f` ("" if none was thrown; other exceptions pass).
inline std::string input_error(const std::function<void()>& f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

}  // namespace medmesh::testing
