/* The board interface of the firmware examples (cross/firmware, cross/consumer):
 * where text goes, how a run ends, and the stack high-water mark. One C file
 * per board implements it: mps3_an547.c (Cortex-M55 on qemu-system-arm, Arm
 * semihosting), hosted.c (Linux: stdout, exit). A device port writes its own
 * (UART, its fault handling) and keeps the rest of the firmware. */
#pragma once

#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

void sqhoi_board_write(const char* text);
__attribute__((noreturn)) void sqhoi_board_exit(int status);
/* Bytes of the stack ever used so far (the reset handler painted it; the
 * deepest word no longer holding the paint), or 0 where the board cannot
 * measure it (hosted). */
uint32_t sqhoi_board_stack_high_water(void);
/* The stack's size in bytes (0: unknown). */
uint32_t sqhoi_board_stack_size(void);

#ifdef __cplusplus
}
#endif
