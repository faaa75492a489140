// The program's report as text lines, the same bytes on the chip and on the host: decimal integers,
// hex, and doubles as their IEEE-754 bit patterns (exact: the comparison reads them back), buffered
// and handed to board_write in blocks (one semihosting call per block on the chip). No printf: the
// firmware links no I/O library.
#pragma once

#include <cstdint>

namespace cdpr::firmware {

class Trace {
 public:
  Trace& text(const char* s);
  Trace& u(std::uint64_t v);                // decimal
  Trace& i(std::int64_t v);                 // decimal, signed
  Trace& hex(std::uint32_t v, int digits);  // fixed width, lower case
  Trace& bits(double v);                    // the 64 bits as 16 hex digits
  Trace& fixed(double v, int decimals);     // for people (# lines); not compared
  Trace& ch(char c) { return put(c); }
  Trace& sp() { return put(' '); }
  void line() {
    put('\n');
    if (n_ > kSize - 256) flush();
  }
  void flush();

 private:
  static constexpr int kSize = 4096;
  Trace& put(char c) {
    if (n_ == kSize) flush();
    buf_[n_++] = c;
    return *this;
  }
  char buf_[kSize];
  int n_ = 0;
};

}  // namespace cdpr::firmware
