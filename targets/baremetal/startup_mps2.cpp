// Reset and fault handlers of the MPS2 AN500 image: the FPU enabled before any floating-point
// instruction (CPACR), .data copied, .bss zeroed, the stack painted, constructors run, main's return
// value the emulator's exit code. A fault reports itself and exits (a hung emulator would only time out).
#include <cstdint>
#include <cstring>

#include "board.hpp"
#include "trace.hpp"

extern "C" {
extern std::uint32_t _data_load, _data_start, _data_end, _bss_start, _bss_end, _stack_top;
extern void (*__init_array_start[])();
extern void (*__init_array_end[])();
int main();
[[noreturn]] void reset_handler();
[[noreturn]] void fault_handler();
void systick_handler();
}

namespace {
volatile std::uint32_t& reg(std::uint32_t address) {
  return *reinterpret_cast<volatile std::uint32_t*>(address);
}
}  // namespace

[[noreturn]] void reset_handler() {
  reg(0xE000ED88u) |= 0xFu << 20;  // CPACR: CP10 and CP11 (the FPU), full access
  asm volatile("dsb\n\tisb" ::: "memory");
  std::memcpy(&_data_start, &_data_load,
              static_cast<std::size_t>(reinterpret_cast<char*>(&_data_end) - reinterpret_cast<char*>(&_data_start)));
  std::memset(&_bss_start, 0,
              static_cast<std::size_t>(reinterpret_cast<char*>(&_bss_end) - reinterpret_cast<char*>(&_bss_start)));
  cdpr::firmware::board_paint_stack();
  for (void (**f)() = __init_array_start; f < __init_array_end; ++f) (*f)();
  cdpr::firmware::board_exit(main());
}

[[noreturn]] void fault_handler() {
  std::uint32_t ipsr = 0;
  asm volatile("mrs %0, ipsr" : "=r"(ipsr));
  cdpr::firmware::Trace t;
  t.text("FAULT exception ")
      .u(ipsr & 0x1FF)
      .text(" cfsr ")
      .hex(reg(0xE000ED28u), 8)
      .text(" hfsr ")
      .hex(reg(0xE000ED2Cu), 8);
  t.line();
  t.flush();
  cdpr::firmware::board_exit(1);
}

using Handler = void (*)();
// Cortex-M7 system exceptions (ARMv7-M): initial SP, reset, NMI, HardFault, MemManage, BusFault,
// UsageFault, 4 reserved, SVCall, DebugMonitor, reserved, PendSV, SysTick.
__attribute__((section(".isr_vector"), used)) const Handler vector_table[16] = {reinterpret_cast<Handler>(&_stack_top),
                                                                                reset_handler,
                                                                                fault_handler,
                                                                                fault_handler,
                                                                                fault_handler,
                                                                                fault_handler,
                                                                                fault_handler,
                                                                                nullptr,
                                                                                nullptr,
                                                                                nullptr,
                                                                                nullptr,
                                                                                fault_handler,
                                                                                fault_handler,
                                                                                nullptr,
                                                                                fault_handler,
                                                                                systick_handler};
