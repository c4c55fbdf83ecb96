// A Status as one line for the desktop tools: the message, the plan op it is
// about (position and name, when ValidatePlan or the Runtime named one) and
// the expected / found numbers.
#pragma once

#include <string>

#include "kernels/status.hpp"

namespace sqhoi::tools {

inline std::string StatusText(const Status& s) {
  std::string text = s.message;
  if (s.op >= 0) {
    text += " (op " + std::to_string(s.op);
    if (s.op_name != nullptr) text += std::string(" '") + s.op_name + "'";
    text += ")";
  }
  return text + " (expected " + std::to_string(s.expected) + ", found " + std::to_string(s.found) + ")";
}

}  // namespace sqhoi::tools
