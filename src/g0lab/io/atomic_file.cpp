#include "g0lab/io/atomic_file.hpp"

#include "g0lab/core/error.hpp"

#include <cstdio>
#include <fmt/format.h>
#include <unistd.h>

namespace g0lab::io {

void write_atomically(const std::filesystem::path& path, std::string_view content) {
  if (path.has_parent_path())
    std::filesystem::create_directories(path.parent_path());
  const auto tmp = path.string() + fmt::format(".tmp{}", ::getpid());
  std::FILE* f = std::fopen(tmp.c_str(), "wb");
  if (!f)
    throw RunError(fmt::format("cannot write {}", tmp));
  const bool ok = std::fwrite(content.data(), 1, content.size(), f) == content.size() &&
                  std::fflush(f) == 0 && ::fsync(::fileno(f)) == 0;
  std::fclose(f);
  if (!ok) {
    std::filesystem::remove(tmp);
    throw RunError(fmt::format("cannot write {} (disk full?)", path.string()));
  }
  std::filesystem::rename(tmp, path);
}

} // namespace g0lab::io
