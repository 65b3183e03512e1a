// Numbers as text for the hand-written text formats (NRRD headers, SVG figures, messages): one
// snprintf with the caller's format, so each writer keeps its own precision.
#pragma once
#include <cstdio>
#include <string>

namespace ivmesh {

inline std::string format_number(double v, const char* format) {
  char b[48];
  std::snprintf(b, sizeof b, format, v);
  return b;
}

}  // namespace ivmesh
