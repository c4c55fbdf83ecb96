// LoadError: what every desktop reader throws on malformed input. The message
// names the file, the tensor or field, and the problem (expected vs found).
#pragma once

#include <stdexcept>
#include <string>

namespace sqhoi::codegen {

class LoadError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

}  // namespace sqhoi::codegen
