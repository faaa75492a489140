// Why Ξ loses rank: the cables' lines (through A_i along t_i, eq. 5) meet in one point. Lines
// through a common point span only three of the six dimensions of wrenches, so k concurrent cables
// contribute rank 3 at most, and Ξ (n × 6) is singular once k ≥ 4: every 5-cable layout whose
// attachments are a scaled copy of its pulley layout is singular at every level pose (every cable
// then points at the centre of the scaling), and so are 4 cables doing the same.
#pragma once

#include <Eigen/LU>

#include "cdpr/kinematics/pose_kinematics.hpp"

namespace cdpr {

struct CableConcurrency {
  Vec3<double> point = Vec3<double>::Zero();  // the point nearest every cable line (least squares)
  int count = 0;                              // cables whose line passes within the tolerance of it
  int cables[kMaxCables] = {};                // their indices
  double distance[kMaxCables] = {};           // each cable line's distance from the point, m
  bool parallel = false;                      // the lines are (nearly) parallel: they meet at infinity
};

// The point nearest the lines of all cables at `kin`'s pose, and the cables within `tolerance` (m)
// of it; when fewer than four are, the point nearest the four lines that come closest is tried too
// (at most C(5,4) = 5 subsets), so a singularity made by four of five cables is named.
inline void cable_concurrency(const PoseKinematics<double>& kin, double tolerance, CableConcurrency& out) {
  out = CableConcurrency{};
  const int n = kin.n;
  auto solve = [&](const int* which, int count, Vec3<double>& p) {
    Mat3<double> A = Mat3<double>::Zero();
    Vec3<double> b = Vec3<double>::Zero();
    for (int k = 0; k < count; ++k) {
      const CableGeometry<double>& c = kin.cables[which[k]];
      const Mat3<double> perp = Mat3<double>::Identity() - c.t * c.t.transpose();
      A += perp;
      b += perp * c.a;
    }
    const Eigen::FullPivLU<Mat3<double>> lu(A);
    if (lu.rank() < 3) return false;  // parallel lines
    p = lu.solve(b);
    return true;
  };
  auto fill = [&](const Vec3<double>& p, CableConcurrency& r) {
    r.point = p;
    r.count = 0;
    for (int i = 0; i < n; ++i) {
      const CableGeometry<double>& c = kin.cables[i];
      const Vec3<double> d = p - c.a;
      r.distance[i] = (d - c.t * c.t.dot(d)).norm();
      if (r.distance[i] <= tolerance) r.cables[r.count++] = i;
    }
  };
  int all[kMaxCables] = {0, 1, 2, 3, 4};
  for (int i = 0; i < n; ++i) all[i] = i;
  Vec3<double> p;
  if (!solve(all, n, p)) {
    out.parallel = true;
    out.count = n;
    for (int i = 0; i < n; ++i) out.cables[i] = i;
    return;
  }
  fill(p, out);
  if (out.count >= 4 || n < 5) return;
  for (int skip = 0; skip < n; ++skip) {  // four of five
    int four[4];
    int m = 0;
    for (int i = 0; i < n; ++i)
      if (i != skip) four[m++] = i;
    CableConcurrency r;
    if (solve(four, 4, p)) {
      fill(p, r);
      if (r.count > out.count) out = r;
    }
  }
}

}  // namespace cdpr
