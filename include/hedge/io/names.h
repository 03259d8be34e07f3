// "Did you mean ...?" for a mistyped name: scenario keys, subcommands, robot names.
#pragma once

#include <optional>
#include <span>
#include <string>
#include <string_view>

#include <fmt/format.h>

namespace hedge {

// The name in `valid` that `typed` was most likely meant to be, if one is plausibly close: within
// a small edit distance (insertions, deletions, substitutions and swapped neighbours, ignoring
// case), or containing it / contained in it ("rate" for "failure_rate"). None otherwise.
std::optional<std::string_view> NearestName(std::string_view typed,
                                            std::span<const std::string_view> valid);

// "1 robot", "2 robots", "0 robots": a count with its noun in the right number. `plural`
// defaults to singular + "s".
inline std::string Counted(long long count, std::string_view singular,
                           std::string_view plural = {}) {
  if (count == 1) return fmt::format("1 {}", singular);
  if (plural.empty()) return fmt::format("{} {}s", count, singular);
  return fmt::format("{} {}", count, plural);
}

}  // namespace hedge
