#pragma once

// Fixed-point text of a number with a given count of decimals ("0.125"),
// for summaries, reports and messages (FormatDouble in yaml_fields.h is the
// full-precision form for files).

#include <sstream>
#include <string>

namespace org {

inline std::string FormatFixed(double value, int decimals) {
  std::ostringstream s;
  s.setf(std::ios::fixed);
  s.precision(decimals);
  s << value;
  return s.str();
}

}  // namespace org
