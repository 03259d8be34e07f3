// File output that never leaves a half-written file behind.
#pragma once

#include <functional>
#include <ostream>
#include <string>
#include <string_view>

namespace hedge {

// Writes `bytes` to `path` atomically: to a temporary file beside it, then renamed over it.
// Throws std::runtime_error naming the path when it cannot; then no file is left.
void WriteFileAtomically(const std::string& path, std::string_view bytes);

// The same with the bytes that `write` writes to the stream it is given (the temporary file):
// a document of tens of megabytes goes to the file as it is made instead of through memory.
// An exception from `write` leaves no file either and is passed on.
void WriteFileAtomically(const std::string& path,
                         const std::function<void(std::ostream& out)>& write);

}  // namespace hedge
