// "Did you mean ...?" for a mistyped name: scenario keys, subcommands, robot names.
#pragma once

#include <optional>
#include <span>
#include <string_view>

namespace hedge {

// The name in `valid` that `typed` was most likely meant to be, if one is plausibly close: within
// a small edit distance (insertions, deletions, substitutions and swapped neighbours, ignoring
// case), or containing it / contained in it ("rate" for "failure_rate"). None otherwise.
std::optional<std::string_view> NearestName(std::string_view typed,
                                            std::span<const std::string_view> valid);

}  // namespace hedge
