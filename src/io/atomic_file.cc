#include "hedge/io/atomic_file.h"

#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <system_error>

#include <fmt/format.h>
#include <unistd.h>

namespace hedge {

void WriteFileAtomically(const std::string& path, std::string_view bytes) {
  WriteFileAtomically(path, [bytes](std::ostream& out) {
    out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  });
}

void WriteFileAtomically(const std::string& path,
                         const std::function<void(std::ostream& out)>& write) {
  namespace fs = std::filesystem;
  const fs::path target(path);
  const fs::path temporary =
      target.parent_path() / fmt::format(".{}.tmp{}", target.filename().string(), ::getpid());
  const auto remove_temporary = [&] {
    std::error_code ignored;
    fs::remove(temporary, ignored);
  };
  {
    std::ofstream out(temporary, std::ios::binary | std::ios::trunc);
    if (!out) throw std::runtime_error(fmt::format("cannot write '{}'", path));
    try {
      write(out);
    } catch (...) {
      out.close();
      remove_temporary();
      throw;
    }
    out.close();
    if (!out) {
      remove_temporary();
      throw std::runtime_error(fmt::format("cannot write '{}'", path));
    }
  }
  std::error_code error;
  fs::rename(temporary, target, error);
  if (error) {
    remove_temporary();
    throw std::runtime_error(fmt::format("cannot write '{}': {}", path, error.message()));
  }
}

}  // namespace hedge
