// Text for a POSIX shell: the report's python call and the cluster job scripts.
#pragma once

#include <string>

namespace g0lab {

// One shell word whatever the text holds: single quotes, each ' written as '\''.
inline std::string shell_quote(const std::string& s) {
  std::string q = "'";
  for (char c : s)
    q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

} // namespace g0lab
