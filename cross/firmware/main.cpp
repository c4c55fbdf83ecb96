// Firmware example entry: run the workload once, print the verdict through
// the board, return 0 only if the checksum matches the committed golden.
#include "cross/board/board.h"
#include "cross/firmware/workload.hpp"

namespace {

// No printf: newlib's stdio would bring malloc into the link.
void WriteHex(uint32_t v) {
  char text[11] = "0x";
  for (int i = 0; i < 8; ++i) text[2 + i] = "0123456789abcdef"[(v >> (28 - 4 * i)) & 0xFu];
  text[10] = '\0';
  sqhoi_board_write(text);
}

void WriteDecimal(uint32_t v) {
  char text[11];
  int n = 10;
  text[n] = '\0';
  do {
    text[--n] = static_cast<char>('0' + v % 10);
    v /= 10;
  } while (v != 0);
  sqhoi_board_write(text + n);
}

}  // namespace

int main() {
  const sqhoi::firmware::WorkloadResult r = sqhoi::firmware::RunWorkload();
  sqhoi_board_write("sqhoi firmware: ");
  sqhoi_board_write(r.name);
  sqhoi_board_write("\n  frames ");
  WriteDecimal(static_cast<uint32_t>(r.frames));
  sqhoi_board_write(", arena bytes ");
  WriteDecimal(static_cast<uint32_t>(r.arena_bytes));
  sqhoi_board_write("\n");
  if (!r.status.ok()) {
    sqhoi_board_write("  error: ");
    sqhoi_board_write(r.status.message);
    sqhoi_board_write("\n");
    return 2;
  }
  // Stack painted by the reset handler: the deepest word the run touched.
  sqhoi_board_write("  stack high-water ");
  WriteDecimal(sqhoi_board_stack_high_water());
  sqhoi_board_write(" of ");
  WriteDecimal(sqhoi_board_stack_size());
  sqhoi_board_write(" bytes\n");
  sqhoi_board_write("  checksum ");
  WriteHex(r.checksum);
  sqhoi_board_write(", expected ");
  WriteHex(r.expected);
  const bool match = r.checksum == r.expected;
  sqhoi_board_write(match ? "\n  checksum ok\n" : "\n  checksum MISMATCH\n");
  return match ? 0 : 1;
}
