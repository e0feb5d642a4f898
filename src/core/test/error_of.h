// Test helper shared by the modules' tests: the message of the hindsight::Error
// a call throws, or "" when it throws none.
#pragma once

#include <functional>
#include <string>

#include "core/error.h"

namespace hindsight::testing {

inline std::string ErrorOf(const std::function<void()>& f) {
  try {
    f();
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

}  // namespace hindsight::testing
