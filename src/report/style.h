// Colours and number formatting shared by the figures (internal to src/report).
#pragma once

#include <cstdio>
#include <string>

namespace gridrl::report {

// Okabe-Ito colours: distinguishable with the common colour-vision deficiencies.
inline std::string series_color(size_t i) {
  static const char* const kColors[] = {"#0072b2", "#d55e00", "#009e73", "#cc79a7",
                                        "#e69f00", "#56b4e9", "#000000", "#999933"};
  return kColors[i % 8];
}

inline std::string fmt(const char* format, double value) {
  char buf[64];
  std::snprintf(buf, sizeof buf, format, value);
  return buf;
}

}  // namespace gridrl::report
