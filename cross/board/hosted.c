/* The board interface on an OS (the firmware examples built for Linux, run
 * natively or under qemu-user): text to stdout, exit(). The stack is the OS's:
 * not measured here (sqhoi_board_stack_high_water returns 0). */
#include <stdio.h>
#include <stdlib.h>

#include "board.h"

void sqhoi_board_write(const char* text) {
  fputs(text, stdout);
  fflush(stdout);
}

void sqhoi_board_exit(int status) { exit(status); }

uint32_t sqhoi_board_stack_high_water(void) { return 0; }

uint32_t sqhoi_board_stack_size(void) { return 0; }
