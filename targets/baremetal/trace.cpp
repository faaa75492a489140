#include "trace.hpp"

#include <cstring>

#include "board.hpp"

namespace cdpr::firmware {

Trace& Trace::text(const char* s) {
  while (*s != '\0') put(*s++);
  return *this;
}

Trace& Trace::u(std::uint64_t v) {
  char digits[20];
  int k = 0;
  do {
    digits[k++] = static_cast<char>('0' + v % 10);
    v /= 10;
  } while (v != 0);
  while (k > 0) put(digits[--k]);
  return *this;
}

Trace& Trace::i(std::int64_t v) {
  if (v < 0) {
    put('-');
    return u(static_cast<std::uint64_t>(-(v + 1)) + 1);
  }
  return u(static_cast<std::uint64_t>(v));
}

Trace& Trace::hex(std::uint32_t v, int digits) {
  for (int k = digits - 1; k >= 0; --k) put("0123456789abcdef"[(v >> (4 * k)) & 0xF]);
  return *this;
}

Trace& Trace::bits(double v) {
  std::uint64_t b = 0;
  std::memcpy(&b, &v, sizeof b);
  hex(static_cast<std::uint32_t>(b >> 32), 8);
  return hex(static_cast<std::uint32_t>(b), 8);
}

Trace& Trace::fixed(double v, int decimals) {
  if (v != v) return text("nan");
  if (v < 0) {
    put('-');
    v = -v;
  }
  double scale = 1.0;
  for (int k = 0; k < decimals; ++k) scale *= 10.0;
  if (v * scale > 1.8e19) return text("big");
  const std::uint64_t all = static_cast<std::uint64_t>(v * scale + 0.5);
  const std::uint64_t whole = all / static_cast<std::uint64_t>(scale);
  u(whole);
  if (decimals == 0) return *this;
  put('.');
  std::uint64_t frac = all - whole * static_cast<std::uint64_t>(scale);
  char digits[20];
  for (int k = decimals - 1; k >= 0; --k) {
    digits[k] = static_cast<char>('0' + frac % 10);
    frac /= 10;
  }
  for (int k = 0; k < decimals; ++k) put(digits[k]);
  return *this;
}

void Trace::flush() {
  if (n_ > 0) board_write(buf_, n_);
  n_ = 0;
}

}  // namespace cdpr::firmware
