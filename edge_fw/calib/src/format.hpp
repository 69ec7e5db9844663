#pragma once
// Numbers in error messages: shortest-ish form (%.10g), "nan" / "inf" as printf writes them.
#include <cstdio>
#include <string>

namespace edgegrasp::edge_fw::calib::detail {

inline std::string num(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.10g", v);
  return buf;
}

}  // namespace edgegrasp::edge_fw::calib::detail
