// sqhoi::Status: the error value of every kernel and runtime entry point.
// No heap, no exceptions: the message is a static string naming what and
// where; `expected` / `found` carry the numbers that did not match.
#pragma once

#include <cstdint>

namespace sqhoi {

enum class StatusCode : uint8_t {
  kOk = 0,
  kInvalidArgument,     // a value or shape the callee cannot accept
  kBufferTooSmall,      // caller buffer (arena, scratch, output) too small
  kFailedPrecondition,  // call order misuse (e.g. infer before any frame)
  kUnsupported,         // a parameter combination not implemented
};

struct Status {
  StatusCode code = StatusCode::kOk;
  const char* message = "ok";  // static storage, never owned
  int64_t expected = 0;
  int64_t found = 0;
  // An error about one op of a plan (ValidatePlan, Runtime): the op's
  // position in the plan's op lists (frame ops first, then clip ops) and its
  // name, which the plan owns (its names table); -1 / nullptr otherwise.
  int32_t op = -1;
  const char* op_name = nullptr;

  constexpr bool ok() const { return code == StatusCode::kOk; }
  static constexpr Status Ok() { return {}; }
  static constexpr Status Error(StatusCode c, const char* msg, int64_t expected = 0,
                                int64_t found = 0) {
    return {c, msg, expected, found};
  }
  // This error, naming the plan op it is about.
  constexpr Status AtOp(int32_t position, const char* name) const {
    Status s = *this;
    s.op = position, s.op_name = name;
    return s;
  }
};

constexpr const char* StatusCodeName(StatusCode c) {
  switch (c) {
    case StatusCode::kOk: return "ok";
    case StatusCode::kInvalidArgument: return "invalid argument";
    case StatusCode::kBufferTooSmall: return "buffer too small";
    case StatusCode::kFailedPrecondition: return "failed precondition";
    case StatusCode::kUnsupported: return "unsupported";
  }
  return "unknown";
}

}  // namespace sqhoi

// Propagate a non-ok Status to the caller.
#define SQHOI_RETURN_IF_ERROR(expr)            \
  do {                                         \
    const ::sqhoi::Status sqhoi_status_ = (expr); \
    if (!sqhoi_status_.ok()) return sqhoi_status_; \
  } while (0)
