/* Board support of the firmware example on MPS3 AN547 (Cortex-M55): vector
 * table, reset handler, and output/exit through Arm semihosting (qemu
 * -semihosting, or a debugger). A real device replaces this file (UART, its
 * own fault handling) and the linker script; nothing else changes. */
#include <stdint.h>

#include "board.h"

extern uint32_t __data_load[], __data_start[], __data_end[], __bss_start[], __bss_end[];
extern uint32_t __stack_limit[];  /* lowest word of the stack (the linker script's .stack) */
/* Declared as a function only so it can sit in the table of handlers. */
extern void __stack_top(void);
extern void (*__init_array_start[])(void);
extern void (*__init_array_end[])(void);
int main(void);

enum {
  kSysWrite0 = 0x04,                     /* write a NUL-terminated string */
  kSysExit = 0x18,                       /* stop; r1 is the reason code */
  kAdpStoppedApplicationExit = 0x20026,  /* qemu exits with status 0 */
  kAdpStoppedRunTimeError = 0x20023,     /* qemu exits with status 1 */
};

static int Semihost(int op, const void* arg) {
  register int r0 __asm__("r0") = op;
  register const void* r1 __asm__("r1") = arg;
  __asm__ volatile("bkpt 0xAB" : "+r"(r0) : "r"(r1) : "memory");
  return r0;
}

void sqhoi_board_write(const char* text) { Semihost(kSysWrite0, text); }

void sqhoi_board_exit(int status) {
  Semihost(kSysExit, (const void*)(uintptr_t)(status == 0 ? kAdpStoppedApplicationExit : kAdpStoppedRunTimeError));
  for (;;) {
  }
}

/* Stack painting: the reset handler fills the unused stack with this word;
 * the high-water mark is the deepest word that no longer holds it. */
enum { kStackPaint = 0x5A5A5A5Au };

uint32_t sqhoi_board_stack_size(void) {
  return (uint32_t)((uintptr_t)__stack_top - (uintptr_t)__stack_limit);
}

uint32_t sqhoi_board_stack_high_water(void) {
  const uint32_t* word = __stack_limit;
  const uint32_t* const top = (const uint32_t*)(uintptr_t)__stack_top;
  while (word < top && *word == kStackPaint) ++word;
  return (uint32_t)((uintptr_t)top - (uintptr_t)word);
}

static void FaultHandler(void) {
  sqhoi_board_write("sqhoi firmware: fault exception\n");
  sqhoi_board_exit(3);
}

void Reset_Handler(void) {
  /* Full access to CP10/CP11 (FPU and MVE) before any floating-point code. */
  volatile uint32_t* const cpacr = (volatile uint32_t*)0xE000ED88u;
  *cpacr |= 0xFu << 20;
  __asm__ volatile("dsb\n\tisb" ::: "memory");
  /* Paint the stack below this frame (a 64-byte margin under sp). */
  uintptr_t sp;
  __asm__ volatile("mov %0, sp" : "=r"(sp));
  for (volatile uint32_t* w = __stack_limit; (uintptr_t)w < sp - 64u; ++w) *w = kStackPaint;
  for (uint32_t *src = __data_load, *dst = __data_start; dst < __data_end;) *dst++ = *src++;
  for (uint32_t* dst = __bss_start; dst < __bss_end;) *dst++ = 0;
  for (void (**init)(void) = __init_array_start; init < __init_array_end; ++init) (*init)();
  sqhoi_board_exit(main());
}

/* Initial stack pointer, then the exception handlers (core exceptions only:
 * the example uses no interrupts). */
__attribute__((section(".vectors"), used)) void (*const sqhoi_vectors[16])(void) = {
    __stack_top,
    Reset_Handler,
    FaultHandler, /* NMI */
    FaultHandler, /* HardFault */
    FaultHandler, /* MemManage */
    FaultHandler, /* BusFault */
    FaultHandler, /* UsageFault */
    FaultHandler, /* SecureFault */
    0, 0, 0,
    FaultHandler, /* SVCall */
    FaultHandler, /* DebugMonitor */
    0,
    FaultHandler, /* PendSV */
    FaultHandler, /* SysTick */
};
