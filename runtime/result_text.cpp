#include "runtime/result_text.hpp"

namespace sqhoi {

TextBuffer::TextBuffer(char* data, int64_t capacity) : data_(data), capacity_(data == nullptr ? 0 : capacity) {
  if (capacity_ > 0) data_[0] = '\0';
}

void TextBuffer::Put(char c) {
  if (size_ + 1 >= capacity_) {
    truncated_ = true;
    return;
  }
  data_[size_++] = c;
  data_[size_] = '\0';
}

TextBuffer& TextBuffer::Append(const char* text) {
  if (text == nullptr) return *this;
  for (; *text != '\0'; ++text) Put(*text);
  return *this;
}

TextBuffer& TextBuffer::Append(int64_t value) {
  char digits[20];
  int n = 0;
  // The magnitude as unsigned, so INT64_MIN works too.
  uint64_t v = value < 0 ? ~static_cast<uint64_t>(value) + 1u : static_cast<uint64_t>(value);
  do {
    digits[n++] = static_cast<char>('0' + v % 10u);
    v /= 10u;
  } while (v != 0);
  if (value < 0) Put('-');
  while (n > 0) Put(digits[--n]);
  return *this;
}

TextBuffer& TextBuffer::AppendHex(uint64_t value, int digits) {
  Append("0x");
  if (digits < 1) digits = 1;
  if (digits > 16) digits = 16;
  for (int i = digits - 1; i >= 0; --i) Put("0123456789abcdef"[(value >> (4 * i)) & 0xFu]);
  return *this;
}

TextBuffer& TextBuffer::AppendFloat(float value, int decimals) {
  if (value != value) return Append("nan");
  const bool negative = value < 0.0f;
  const float magnitude = negative ? -value : value;
  if (magnitude > 3.4e38f) return Append(negative ? "-inf" : "inf");
  if (magnitude >= 1e9f) return Append(negative ? "-big" : "big");
  if (decimals < 0) decimals = 0;
  if (decimals > 6) decimals = 6;
  int64_t scale = 1;
  for (int i = 0; i < decimals; ++i) scale *= 10;
  // Integer and fraction apart, so float's 24 bits are not spent on the integer part.
  const int64_t whole = static_cast<int64_t>(magnitude);
  int64_t fraction = static_cast<int64_t>((magnitude - static_cast<float>(whole)) * static_cast<float>(scale) + 0.5f);
  int64_t integer = whole;
  if (fraction >= scale) {
    fraction -= scale;
    ++integer;
  }
  if (negative && (integer != 0 || fraction != 0)) Put('-');
  Append(integer);
  if (decimals > 0) {
    Put('.');
    for (int64_t d = scale / 10; d >= 1; d /= 10) Put(static_cast<char>('0' + (fraction / d) % 10));
  }
  return *this;
}

const char* FormatPrediction(const Result& r, const ModelInfo& info, TextBuffer& out) {
  out.Append("action ").Append(int64_t{r.action}).Append(" '").Append(ActionName(info, r.action)).Append("'");
  if (r.action >= 0 && r.action < r.actions && r.action < kMaxClasses)
    out.Append(" (logit ").AppendFloat(r.action_logits[r.action], 4).Append(")");
  out.Append(", verb ").Append(int64_t{r.verb}).Append(" '").Append(VerbName(info, r.verb)).Append("'");
  out.Append(", noun ").Append(int64_t{r.noun}).Append(" '").Append(NounName(info, r.noun)).Append("'");
  out.Append(", frames ").Append(int64_t{r.frames});
  return out.text();
}

const char* FormatTheta(const Result& r, TextBuffer& out, int decimals) {
  out.Append("theta (e1 e2 ax ay az ez ey ex tx ty tz) =");
  for (int i = 0; i < kThetaSize; ++i) out.Append(" ").AppendFloat(r.theta[i], decimals);
  return out.text();
}

}  // namespace sqhoi
