// The message of the InputError a call throws, or "" when it throws none: tests assert on what it names.
#pragma once
#include <functional>
#include <string>

#include "core/error.h"

namespace dcuprl::testing {

inline std::string input_error_of(const std::function<void()>& call) {
  try {
    call();
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

}  // namespace dcuprl::testing
