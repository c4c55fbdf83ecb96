/* The firmware example's board interface: where text goes and how a run ends. */
#pragma once

#ifdef __cplusplus
extern "C" {
#endif

void sqhoi_board_write(const char* text);
__attribute__((noreturn)) void sqhoi_board_exit(int status);
void Reset_Handler(void);

#ifdef __cplusplus
}
#endif
