// One writer per result folder: a lock file that names its holder (host and pid), held with
// flock(2) for as long as the run lives. A second run on the same folder is refused with the
// holder's name. The kernel releases the lock of a process that dies, so a lock file left by a
// killed run is taken over, and the caller is told whose it was (to warn the user).
#pragma once

#include <filesystem>
#include <string>

namespace g0lab::io {

class FolderLock {
public:
  // Takes `lock_file` or throws FileError naming the holder and the file. `taken_over` is set
  // to the holder of a lock left by a run that died ("host H, pid P"), or left empty.
  FolderLock(std::filesystem::path lock_file, std::string& taken_over);
  ~FolderLock(); // removes the file
  FolderLock(const FolderLock&) = delete;
  FolderLock& operator=(const FolderLock&) = delete;

private:
  std::filesystem::path file_;
  int fd_ = -1;
};

// This machine's host name (as the lock records it).
std::string host_name();

} // namespace g0lab::io
