// What a firmware program needs from its board, and nothing else: a byte sink for its report, an
// exit with a code, and the figures only a chip can give (instructions retired, the painted stack,
// static RAM). board_mps2.cpp implements it on the emulated MPS2 AN500 (semihosting, SysTick under
// QEMU's -icount); board_host.cpp on the host, where the figures are absent (measures() false).
#pragma once

#include <cstdint>

namespace cdpr::firmware {

void board_init();
void board_write(const char* data, int size);
[[noreturn]] void board_exit(int code);

// Whether the figures below are measured (on the chip) or absent (0, on the host).
bool board_measures();
// Instructions retired since an arbitrary origin (mod 2^32): the difference of two readings is the
// count between them.
std::uint32_t board_instructions();
// The stack below the caller painted afresh; the deepest use since then, in bytes.
void board_paint_stack();
std::uint32_t board_stack_high_water();
std::uint32_t board_stack_size();  // bytes reserved for the stack
std::uint32_t board_static_ram();  // .data + .bss bytes

}  // namespace cdpr::firmware
