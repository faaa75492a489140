// The fixed-capacity FIFO against std::deque: random pushes and pops across many wraps, at a
// power-of-two capacity and an odd one (the index wraps by a compare, not a division).
#include <gtest/gtest.h>

#include <algorithm>
#include <deque>
#include <random>

#include "cdpr/util/ring_buffer.hpp"

namespace cdpr {
namespace {

template <int Capacity>
void against_a_deque(unsigned seed) {
  RingBuffer<int, Capacity> ring;
  std::deque<int> model;
  std::mt19937 rng(seed);
  int next = 0;
  for (int op = 0; op < 20000; ++op) {
    if (rng() % 2 == 0) {
      const bool pushed = ring.push(next);
      ASSERT_EQ(pushed, static_cast<int>(model.size()) < Capacity) << "op " << op;
      if (pushed) model.push_back(next);
      ++next;
    } else if (rng() % 4 == 0) {  // a bulk pop of 0-4, across the wrap when it falls there
      int out[4] = {-1, -1, -1, -1};
      const int max = static_cast<int>(rng() % 5);
      const int took = ring.pop_into(out, max);
      ASSERT_EQ(took, std::min<int>(max, static_cast<int>(model.size()))) << "op " << op;
      for (int k = 0; k < took; ++k) {
        EXPECT_EQ(out[k], model.front()) << "op " << op;
        model.pop_front();
      }
      for (int k = took; k < 4; ++k) EXPECT_EQ(out[k], -1) << "op " << op << ": written beyond what was taken";
    } else {
      int out = -1;
      const bool popped = ring.pop(out);
      ASSERT_EQ(popped, !model.empty()) << "op " << op;
      if (popped) {
        EXPECT_EQ(out, model.front()) << "op " << op;
        model.pop_front();
      }
    }
    ASSERT_EQ(ring.size(), static_cast<int>(model.size()));
    ASSERT_EQ(ring.full(), static_cast<int>(model.size()) == Capacity);
    for (int k = 0; k < ring.size(); ++k) ASSERT_EQ(ring.at(k), model[static_cast<size_t>(k)]) << "op " << op;
    if (!model.empty()) ASSERT_EQ(ring.front(), model.front());
  }
}

TEST(RingBuffer, BehavesAsAFifoAcrossItsWraps) {
  against_a_deque<8>(1);
  against_a_deque<7>(2);
  against_a_deque<1>(3);
}

TEST(RingBuffer, AFullOneRefusesAndKeepsItsContents) {
  RingBuffer<int, 3> ring;
  for (int k = 0; k < 3; ++k) ASSERT_TRUE(ring.push(k));
  EXPECT_FALSE(ring.push(99));
  int out = -1;
  for (int k = 0; k < 3; ++k) {
    ASSERT_TRUE(ring.pop(out));
    EXPECT_EQ(out, k);
  }
  EXPECT_FALSE(ring.pop(out));
  EXPECT_EQ(out, 2);  // a failed pop writes nothing
  ring.push(5);
  ring.clear();
  EXPECT_TRUE(ring.empty());
}

}  // namespace
}  // namespace cdpr
