#pragma once
/// Numbers as text with a fixed count of decimals (the project's CSV files).
#include <cstdio>
#include <string>

namespace mineloop {

/// `v` with `digits` decimals.
inline std::string fixed(double v, int digits = 4) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", digits, v);
  return buf;
}

}  // namespace mineloop
