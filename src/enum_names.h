// The names of a public enum, written once as a table; ToString and the Parse* functions are
// lookups in it, and a name that is not there gets one uniform message:
// "unknown image format 'gif' (expected svg, png or pdf)".
#pragma once

#include <array>
#include <cstddef>
#include <stdexcept>
#include <string>
#include <string_view>
#include <utility>

#include <fmt/format.h>

namespace hedge::internal {

template <typename Enum, std::size_t N>
using EnumNames = std::array<std::pair<Enum, std::string_view>, N>;

// True if the table lists the enumerators 0, 1, ..., N - 1 in order with distinct, non-empty
// names: with enumerators numbered from 0, a missing one breaks the sequence (tables are
// checked by static_assert beside them; the last one is covered by the round-trip test).
template <typename Enum, std::size_t N>
constexpr bool IsCompleteTable(const EnumNames<Enum, N>& names) {
  for (std::size_t i = 0; i < N; ++i) {
    if (static_cast<std::size_t>(names[i].first) != i || names[i].second.empty()) return false;
    for (std::size_t j = 0; j < i; ++j) {
      if (names[j].second == names[i].second) return false;
    }
  }
  return true;
}

template <typename Enum, std::size_t N>
constexpr std::string_view NameOf(const EnumNames<Enum, N>& names, Enum value) {
  for (const auto& [enumerator, name] : names) {
    if (enumerator == value) return name;
  }
  return "unknown";
}

// "a", "a or b", "a, b or c".
template <typename Enum, std::size_t N>
std::string AlternativesOf(const EnumNames<Enum, N>& names) {
  std::string out;
  for (std::size_t i = 0; i < N; ++i) {
    if (i > 0) out += i + 1 == N ? " or " : ", ";
    out += names[i].second;
  }
  return out;
}

// The enumerator named `text`; throws std::invalid_argument "unknown `what` 'text' (expected
// ...)" listing every name.
template <typename Enum, std::size_t N>
Enum ParseName(const EnumNames<Enum, N>& names, std::string_view what, std::string_view text) {
  for (const auto& [enumerator, name] : names) {
    if (name == text) return enumerator;
  }
  throw std::invalid_argument(
      fmt::format("unknown {} '{}' (expected {})", what, text, AlternativesOf(names)));
}

}  // namespace hedge::internal
