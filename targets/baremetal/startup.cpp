// Minimal reset handler and vector table: copy .data, zero .bss, run constructors, call main.
#include <cstdint>
#include <cstring>

extern "C" {
extern std::uint32_t _data_load, _data_start, _data_end, _bss_start, _bss_end, _stack_top;
extern void (*__init_array_start[])();
extern void (*__init_array_end[])();
int main();
[[noreturn]] void reset_handler();
}

[[noreturn]] void reset_handler() {
  std::memcpy(&_data_start, &_data_load,
              static_cast<std::size_t>(reinterpret_cast<char*>(&_data_end) - reinterpret_cast<char*>(&_data_start)));
  std::memset(&_bss_start, 0,
              static_cast<std::size_t>(reinterpret_cast<char*>(&_bss_end) - reinterpret_cast<char*>(&_bss_start)));
  for (void (**f)() = __init_array_start; f < __init_array_end; ++f) (*f)();
  main();
  for (;;) {
  }
}

__attribute__((section(".isr_vector"), used))
const void* const vector_table[2] = {&_stack_top, reinterpret_cast<const void*>(&reset_handler)};
