#pragma once
// printf-style formatting into a std::string, for the stages' summary lines.
#include <cstdio>
#include <string>

namespace remesh {

inline std::string format(const char* pattern, auto... values) {
  char text[640];
  std::snprintf(text, sizeof text, pattern, values...);
  return text;
}

}  // namespace remesh
