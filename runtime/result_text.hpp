// Printing a Result by name, without printf or a heap (newlib's stdio would
// bring malloc into firmware): TextBuffer appends text, integers and floats
// to a caller buffer, always NUL-terminated, truncating when full.
#pragma once

#include <cstdint>

#include "runtime/model_info.hpp"
#include "runtime/runtime.hpp"

namespace sqhoi {

class TextBuffer {
 public:
  TextBuffer(char* data, int64_t capacity);  // capacity >= 1 (else nothing is written)
  TextBuffer& Append(const char* text);
  TextBuffer& Append(int64_t value);
  TextBuffer& AppendHex(uint64_t value, int digits);  // "0x" + `digits` lowercase hex digits
  // Fixed point with `decimals` (0..6) digits, rounded half away from zero;
  // "nan", "inf", "-inf"; magnitudes >= 1e9 as "big" / "-big".
  TextBuffer& AppendFloat(float value, int decimals);
  const char* text() const { return data_; }
  int64_t size() const { return size_; }
  bool truncated() const { return truncated_; }

 private:
  void Put(char c);
  char* data_;
  int64_t capacity_;
  int64_t size_ = 0;
  bool truncated_ = false;
};

// One line: "action 12 'place lotion' (logit 3.1416), verb 1 'place', noun 2
// 'lotion', frames 16" (names from `info`; "?" where there are none). Returns
// `out`'s text.
const char* FormatPrediction(const Result& result, const ModelInfo& info, TextBuffer& out);
// "theta e1 e2 ax ay az ez ey ex tx ty tz = 0.5000 ..." (the decoded superquadric).
const char* FormatTheta(const Result& result, TextBuffer& out, int decimals = 4);

}  // namespace sqhoi
