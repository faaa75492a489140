// The board on the host: the report to stdout, the exit code to the shell, no chip figures.
#include <cstdio>
#include <cstdlib>

#include "board.hpp"

namespace cdpr::firmware {

void board_init() {}
void board_write(const char* data, int size) {
  std::fwrite(data, 1, static_cast<std::size_t>(size), stdout);
}
void board_exit(int code) {
  std::fflush(stdout);
  std::exit(code);
}
bool board_measures() {
  return false;
}
std::uint32_t board_instructions() {
  return 0;
}
void board_paint_stack() {}
std::uint32_t board_stack_high_water() {
  return 0;
}
std::uint32_t board_stack_size() {
  return 0;
}
std::uint32_t board_static_ram() {
  return 0;
}

}  // namespace cdpr::firmware
