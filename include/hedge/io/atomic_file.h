// File output that never leaves a half-written file behind.
#pragma once

#include <string>
#include <string_view>

namespace hedge {

// Writes `bytes` to `path` atomically: to a temporary file beside it, then renamed over it.
// Throws std::runtime_error naming the path when it cannot; then no file is left.
void WriteFileAtomically(const std::string& path, std::string_view bytes);

}  // namespace hedge
