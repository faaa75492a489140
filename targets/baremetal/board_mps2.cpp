// The board on the emulated MPS2 AN500: the report and the exit code through ARM semihosting
// (QEMU -semihosting-config enable=on), instructions from SysTick under QEMU's -icount (every
// instruction advances the virtual clock by 2^shift ns, SysTick counts that clock: the ratio is
// calibrated at start on a loop of known length), the stack painted and scanned.
#include <cstdint>

#include "board.hpp"
#include "trace.hpp"

extern "C" {
extern std::uint32_t _data_start, _bss_end, _stack_bottom, _stack_top;
void systick_handler();
}

namespace cdpr::firmware {

namespace {
constexpr std::uint32_t kSysOpen = 0x01, kSysWrite = 0x05, kSysExitExtended = 0x20;
constexpr std::uint32_t kApplicationExit = 0x20026;  // ADP_Stopped_ApplicationExit
constexpr std::uint32_t kPaint = 0xC5AC5AC5u;
constexpr std::uint32_t kSystCsr = 0xE000E010u, kSystRvr = 0xE000E014u, kSystCvr = 0xE000E018u;

int semihost(std::uint32_t op, const void* block) {
  register std::uint32_t r0 asm("r0") = op;
  register const void* r1 asm("r1") = block;
  asm volatile("bkpt 0xab" : "+r"(r0) : "r"(r1) : "memory");
  return static_cast<int>(r0);
}
volatile std::uint32_t& reg(std::uint32_t address) {
  return *reinterpret_cast<volatile std::uint32_t*>(address);
}

int g_console = -1;
volatile std::uint32_t g_wraps = 0;  // SysTick reloads (2^24 ticks each)
std::uint32_t g_instructions_per_tick = 0;

std::uint32_t ticks() {
  std::uint32_t w = 0, c = 0;
  do {
    w = g_wraps;
    c = reg(kSystCvr);
  } while (w != g_wraps);
  return (w << 24) + (0xFFFFFFu - c);
}

// 2·n + 1 instructions (mov, then n × subs/bne).
void spin(std::uint32_t n) {
  asm volatile(
      "mov r0, %0\n"
      "1: subs r0, r0, #1\n"
      "bne 1b\n" ::"r"(n)
      : "r0", "cc");
}
}  // namespace

void board_init() {
  const char name[] = ":tt";
  const std::uint32_t open[3] = {reinterpret_cast<std::uint32_t>(name), 4 /* "w" */, 3};
  g_console = semihost(kSysOpen, open);
  reg(kSystRvr) = 0xFFFFFFu;
  reg(kSystCvr) = 0;
  reg(kSystCsr) = 0x7;  // enable, wrap interrupt, the processor clock
  while (reg(kSystCvr) == 0) {
  }  // the first tick loads the reload value: counting starts from there
  const std::uint32_t n = 500000;
  const std::uint32_t t0 = ticks();
  spin(n);
  const std::uint32_t dt = ticks() - t0;
  g_instructions_per_tick = dt == 0 ? 0 : (2 * n + 1 + dt / 2) / dt;  // rounded
}

void board_write(const char* data, int size) {
  const std::uint32_t block[3] = {static_cast<std::uint32_t>(g_console), reinterpret_cast<std::uint32_t>(data),
                                  static_cast<std::uint32_t>(size)};
  semihost(kSysWrite, block);
}

void board_exit(int code) {
  const std::uint32_t block[2] = {kApplicationExit, static_cast<std::uint32_t>(code)};
  semihost(kSysExitExtended, block);
  for (;;) {
  }
}

bool board_measures() {
  return g_instructions_per_tick != 0;
}
std::uint32_t board_instructions() {
  return ticks() * g_instructions_per_tick;
}

void board_paint_stack() {
  std::uint32_t* sp = nullptr;
  asm volatile("mov %0, sp" : "=r"(sp));
  for (std::uint32_t* p = &_stack_bottom; p < sp - 16; ++p) *p = kPaint;
}
std::uint32_t board_stack_high_water() {
  const std::uint32_t* p = &_stack_bottom;
  while (p < &_stack_top && *p == kPaint) ++p;
  return static_cast<std::uint32_t>(reinterpret_cast<const char*>(&_stack_top) - reinterpret_cast<const char*>(p));
}
std::uint32_t board_stack_size() {
  return static_cast<std::uint32_t>(reinterpret_cast<char*>(&_stack_top) - reinterpret_cast<char*>(&_stack_bottom));
}
std::uint32_t board_static_ram() {
  return static_cast<std::uint32_t>(reinterpret_cast<char*>(&_bss_end) - reinterpret_cast<char*>(&_data_start));
}

}  // namespace cdpr::firmware

void systick_handler() {
  cdpr::firmware::g_wraps = cdpr::firmware::g_wraps + 1;
}
