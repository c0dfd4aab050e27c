// The real command line, run as a user runs it: its exit code and what it printed.
#pragma once

#include <fmt/format.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <string>
#include <sys/wait.h>
#include <unistd.h>

namespace g0lab::test {

struct Outcome {
  int code = -1;
  std::string output; // stdout and stderr
};

// A shell command line: its exit code and what it printed.
inline Outcome run_command(const std::string& command_line) {
  const std::string command = command_line + " 2>&1";
  Outcome o;
  FILE* pipe = popen(command.c_str(), "r");
  std::array<char, 4096> buffer{};
  while (std::fgets(buffer.data(), buffer.size(), pipe))
    o.output += buffer.data();
  const int status = pclose(pipe);
  o.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return o;
}

inline Outcome run_g0lab(const std::string& arguments) {
  // fmt, not string + char*: GCC 12 sees a false out-of-bounds copy in the latter when the
  // string headers come from the precompiled header (-Warray-bounds).
  return run_command(fmt::format("{} {}", G0LAB_BINARY, arguments));
}

// An empty folder under the temporary directory, named for this process (ctest runs a suite's
// tests in parallel processes).
inline std::filesystem::path fresh_folder(const std::string& name) {
  const auto dir = std::filesystem::temp_directory_path() / (name + "_" + std::to_string(getpid()));
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

} // namespace g0lab::test
