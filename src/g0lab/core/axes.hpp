// The names of the three axes, as files, keys and options spell them.
#pragma once

#include <string>

namespace g0lab {

inline const char* axis_name(int axis) {
  return axis == 0 ? "x" : (axis == 1 ? "y" : "z");
}

// The six strain or stress components in Voigt order: xx, yy, zz, yz, xz, xy.
inline const char* voigt_name(int component) {
  static const char* names[6] = {"xx", "yy", "zz", "yz", "xz", "xy"};
  return names[component];
}

// 0, 1, 2 for "x", "y", "z"; -1 for anything else.
inline int axis_index(const std::string& name) {
  return name == "x" ? 0 : name == "y" ? 1 : name == "z" ? 2 : -1;
}

} // namespace g0lab
