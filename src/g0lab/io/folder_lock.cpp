#include "g0lab/io/folder_lock.hpp"

#include "g0lab/core/error.hpp"

#include <cerrno>
#include <cstring>
#include <fcntl.h>
#include <fmt/format.h>
#include <sys/file.h>
#include <unistd.h>

namespace g0lab::io {

namespace fs = std::filesystem;

std::string host_name() {
  char name[256] = {};
  if (::gethostname(name, sizeof name - 1) != 0)
    return "unknown-host";
  return name;
}

namespace {

// What the lock file says of its holder ("host pid"), or "".
std::string holder_of(int fd) {
  char text[300] = {};
  const ssize_t n = ::pread(fd, text, sizeof text - 1, 0);
  if (n <= 0)
    return {};
  std::string s(text, static_cast<std::size_t>(n));
  while (!s.empty() && (s.back() == '\n' || s.back() == ' '))
    s.pop_back();
  const auto space = s.rfind(' ');
  if (space == std::string::npos)
    return s;
  return fmt::format("host {}, pid {}", s.substr(0, space), s.substr(space + 1));
}

} // namespace

FolderLock::FolderLock(fs::path lock_file, std::string& taken_over) : file_(std::move(lock_file)) {
  taken_over.clear();
  fd_ = ::open(file_.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
  if (fd_ < 0)
    throw FileError(fmt::format("{}: cannot open the folder's lock file: {}", file_.string(),
                                std::strerror(errno)));
  if (::flock(fd_, LOCK_EX | LOCK_NB) != 0) {
    const int error = errno;
    const std::string holder = holder_of(fd_);
    ::close(fd_);
    if (error != EWOULDBLOCK)
      throw FileError(
          fmt::format("{}: cannot lock the folder: {}", file_.string(), std::strerror(error)));
    throw FileError(fmt::format("{}: the folder is in use by another g0lab run ({}); wait for it "
                                "to finish or stop it, or use another folder",
                                file_.string(), holder.empty() ? "holder not recorded" : holder));
  }
  // Locked. Text left in the file is that of a run that died holding it.
  taken_over = holder_of(fd_);
  const std::string me = fmt::format("{} {}\n", host_name(), static_cast<long>(::getpid()));
  if (::ftruncate(fd_, 0) != 0 ||
      ::pwrite(fd_, me.data(), me.size(), 0) != static_cast<ssize_t>(me.size())) {
    ::close(fd_);
    throw FileError(fmt::format("{}: cannot write the folder's lock file", file_.string()));
  }
}

FolderLock::~FolderLock() {
  // Removed while still locked, so that no run finds the file of a finished one.
  std::error_code ignored;
  fs::remove(file_, ignored);
  ::close(fd_);
}

} // namespace g0lab::io
