// Errors of the hindsight library.
//
// House rule (STYLE.md §5): bad input from a user or a file throws one of the
// exceptions below, with a message that names the file / field / value and the
// rule it breaks; broken internal invariants abort (HINDSIGHT_CHECK); expected
// outcomes are return values.
#pragma once

#include <fmt/format.h>

#include <cstdio>
#include <cstdlib>
#include <stdexcept>
#include <string>

namespace hindsight {

/// Base of every exception the library throws on purpose.
class Error : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// The content of a log, a score table or an option value breaks a rule.
class InvalidInput : public Error {
 public:
  using Error::Error;
};

/// A file or store could not be opened, read or written.
class IoError : public Error {
 public:
  using Error::Error;
};

/// A feature this build or installation cannot provide, e.g. a command that
/// needs the LibTorch plugin where it is not built or not found (the CLI
/// exits 2, like a usage error: no input is wrong, the request is).
class Unavailable : public Error {
 public:
  using Error::Error;
};

/// Throws InvalidInput with a fmt-formatted message.
template <typename... Args>
[[noreturn]] void ThrowInvalid(fmt::format_string<Args...> f, Args&&... args) {
  throw InvalidInput(fmt::format(f, std::forward<Args>(args)...));
}

/// Throws IoError with a fmt-formatted message.
template <typename... Args>
[[noreturn]] void ThrowIo(fmt::format_string<Args...> f, Args&&... args) {
  throw IoError(fmt::format(f, std::forward<Args>(args)...));
}

namespace internal {
[[noreturn]] inline void CheckFailed(const char* cond, const char* file, int line) {
  std::fprintf(stderr, "hindsight: internal invariant broken: %s at %s:%d\n", cond, file, line);
  std::abort();
}
}  // namespace internal

}  // namespace hindsight

/// Aborts when an internal invariant does not hold (never for user input).
#define HINDSIGHT_CHECK(cond) \
  ((cond) ? (void)0 : ::hindsight::internal::CheckFailed(#cond, __FILE__, __LINE__))
