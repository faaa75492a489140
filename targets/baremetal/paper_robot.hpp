// The paper's 4-cable prototype, Tables 1-2 (as targets/robots/unibo-4cable.yaml), compiled in: a
// board has no file system. One definition for every firmware program of this directory.
#pragma once

#include "cdpr/model/robot.hpp"

namespace cdpr::firmware {

inline Robot paper_robot() {
  using V = Vec3<double>;
  Robot r;
  r.n = 4;
  r.mass = 8.0;
  r.inertia_com << 0.1338, 0.0059, 0.0021, 0.0059, 0.1814, -0.0055, 0.0021, -0.0055, 0.2602;
  r.com = V(0.002, -0.002, 0.200);
  const V d[4] = {V(0.219, -1.316, 0.527), V(2.295, -1.158, 0.521), V(2.153, 0.973, 0.560), V(0.0532, 0.796, 0.532)};
  const V a[4] = {V(-0.144, -0.219, 0.264), V(0.115, -0.233, 0.270), V(0.142, 0.220, 0.266), V(-0.120, 0.236, 0.266)};
  const V x[4] = {V(0, 1, 0), V(-1, 0, 0), V(0, -1, 0), V(1, 0, 0)};
  for (int i = 0; i < 4; ++i) {
    r.cables[i].d = d[i];
    r.cables[i].attachment = a[i];
    r.cables[i].x = x[i];
    r.cables[i].y = V(0, 0, -1);
    r.cables[i].z = x[i].cross(r.cables[i].y);
    r.cables[i].radius = 0.025;
    r.cables[i].winch.node_id = i + 1;
  }
  return r;
}

}  // namespace cdpr::firmware
