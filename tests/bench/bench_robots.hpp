// The robots the benchmarks time: the prototype with n cables (2 = cables 1, 3; 3 = 1-3; 4 = 1-4;
// 5 = 1-4 plus a fifth pulley above the middle of the frame, not in the paper, only to time n = 5).
#pragma once

#include "test_support.hpp"

namespace cdpr::test {

inline Robot bench_robot(int n) {
  if (n == 2) return load_robot("unibo-2cable");
  if (n == 3) return load_robot("unibo-3cable");
  Robot r = load_robot("unibo-4cable");
  if (n == 5) {
    Cable& c = r.cables[4];
    c = r.cables[0];
    c.name[0] = '5';
    c.d = Vec3<double>(1.1, -0.2, 0.56);
    c.attachment = Vec3<double>(0.0, 0.0, 0.27);
    c.winch.node_id = 5;
    r.n = 5;
  }
  return r;
}

}  // namespace cdpr::test
