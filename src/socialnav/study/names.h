// Names of the social-navigation study's enums, from one table per enum, so that
// ToString and Parse cannot disagree. Internal to socialnav/study.
#pragma once

#include <fmt/format.h>

#include <array>
#include <string>
#include <string_view>
#include <utility>

#include "core/error.h"

namespace hindsight::socialnav::study::internal {

/// (value, name) pairs of an enum.
template <typename E, std::size_t N>
using NameTable = std::array<std::pair<E, const char*>, N>;

/// The name of `value` in `table` ("?" when it has none: not a value of E).
template <typename E, std::size_t N>
std::string_view NameOf(const NameTable<E, N>& table, E value) {
  for (const auto& [v, name] : table)
    if (v == value) return name;
  return "?";
}

/// The value named `name`; throws InvalidInput "<what> = "<name>": must be
/// "a", "b" or "c"" otherwise.
template <typename E, std::size_t N>
E ParseName(const NameTable<E, N>& table, std::string_view name, std::string_view what) {
  std::string names;
  for (std::size_t i = 0; i < N; ++i) {
    if (name == table[i].second) return table[i].first;
    names += fmt::format("{}\"{}\"", i == 0 ? "" : i + 1 == N ? " or " : ", ", table[i].second);
  }
  ThrowInvalid("{} = \"{}\": must be {}", what, name, names);
}

}  // namespace hindsight::socialnav::study::internal
