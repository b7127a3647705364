// A number as short text for messages and parameter defaults ("%.<digits>g").
#pragma once
#include <cstdio>
#include <string>

namespace bg::dem {

inline std::string number_text(double v, int digits = 6) {
  char b[40];
  std::snprintf(b, sizeof b, "%.*g", digits, v);
  return b;
}

}  // namespace bg::dem
