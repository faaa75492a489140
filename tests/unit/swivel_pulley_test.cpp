// Swivel-pulley inverse kinematics (eq. 1-2) against an independent geometric construction.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "cdpr/kinematics/pose_kinematics.hpp"
#include "cdpr/kinematics/swivel_pulley.hpp"
#include "test_support.hpp"

namespace cdpr {
namespace {

const Vec3<double> kZero = Vec3<double>::Zero();  // no lever: A given directly

// The paper's cable 1 pulley: horizontal swivel axis z = −i.
Cable paper_cable() {
  Cable c;
  c.d = Vec3<double>(0.219, -1.316, 0.527);
  c.radius = 0.025;
  c.x = Vec3<double>(0, 1, 0);
  c.y = Vec3<double>(0, 0, -1);
  c.z = Vec3<double>(-1, 0, 0);
  return c;
}

struct Construction {
  double psi;
  Vec3<double> b;
  double length;
};

// Independent route: in the plane spanned by the swivel axis and A, the two tangent points of the
// circle are ψ = φ ± acos(r/R) (from (s − r) cosψ + h sinψ = r written as R cos(ψ − φ) = r); keep the
// one from which the cable runs towards A along its direction of travel.
Construction construct(const Cable& c, const Vec3<double>& a) {
  const Vec3<double> rho = a - c.d;
  const Vec3<double> radial = rho - c.z * c.z.dot(rho);  // the component away from the swivel axis
  const Vec3<double> u = radial.normalized();
  const double s = u.dot(rho), h = c.z.dot(rho), r = c.radius;
  const double phi = std::atan2(h, s - r), R = std::hypot(s - r, h);
  Construction best{0, Vec3<double>::Zero(), 0};
  for (double sign : {-1.0, 1.0}) {
    double psi = phi + sign * std::acos(r / R);
    psi = std::atan2(std::sin(psi), std::cos(psi));  // into (−π, π]
    const Vec3<double> centre = c.d + r * u;
    const Vec3<double> b = centre + r * (std::cos(psi) * u + std::sin(psi) * c.z);
    const Vec3<double> travel = std::sin(psi) * u - std::cos(psi) * c.z;  // d(B)/d(−ψ)
    if ((a - b).dot(travel) > 0) best = Construction{psi, b, (a - b).norm() + r * (kPi - psi)};
  }
  return best;
}

TEST(SwivelPulley, MatchesIndependentTangentConstruction) {
  const Cable c = paper_cable();
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> box(-1.0, 1.0);
  int checked = 0;
  for (int trial = 0; trial < 2000; ++trial) {
    const Vec3<double> a = c.d + Vec3<double>(box(rng), box(rng), box(rng));
    CableGeometry<double> g;
    if (swivel_pulley_kinematics(c, a, kZero, g) != Status::kOk) continue;
    const Construction k = construct(c, a);
    EXPECT_NEAR(g.psi, k.psi, 1e-12);
    EXPECT_LT((g.b - k.b).norm(), 1e-12);
    EXPECT_NEAR(g.length, k.length, 1e-12);
    EXPECT_NEAR(g.sin_psi, std::sin(k.psi), 1e-12);
    // σ: the angle of A's radial direction in the pulley frame's (x, y) plane.
    const Vec3<double> rho = a - c.d;
    EXPECT_NEAR(swivel_angle(c, g), std::atan2(c.y.dot(rho), c.x.dot(rho)), 1e-12);
    ++checked;
  }
  EXPECT_GT(checked, 1900);
}

TEST(SwivelPulley, Identities) {
  const Cable c = paper_cable();
  std::mt19937 rng(8);
  std::uniform_real_distribution<double> box(-1.5, 1.5);
  for (int trial = 0; trial < 1000; ++trial) {
    const Vec3<double> a = c.d + Vec3<double>(box(rng), box(rng), box(rng));
    CableGeometry<double> g;
    if (swivel_pulley_kinematics(c, a, kZero, g) != Status::kOk) continue;
    EXPECT_NEAR(g.w.dot(a - c.d), 0.0, 1e-13);                            // A lies in the pulley plane
    EXPECT_NEAR(g.n.dot(g.rho), 0.0, 1e-13);                              // the cable is tangent at B
    EXPECT_LT((g.rho / g.rho_norm - g.t).norm(), 1e-13);                  // t points along B→A
    EXPECT_LT((g.w.cross(g.n) - g.t).norm(), 1e-14);                      // t = w × n (paper's definition)
    EXPECT_NEAR(g.w.dot(c.z), 0.0, 1e-14);                                // w ⟂ swivel axis
    EXPECT_NEAR((g.b - (c.d + c.radius * g.u)).norm(), c.radius, 1e-14);  // B on the pulley circle
  }
}

TEST(SwivelPulley, WrapBeyondPi) {
  const Cable c = paper_cable();
  // A behind the entry point along −z and close to the axis: the cable wraps more than half a turn.
  const Vec3<double> a = c.d + 0.035 * c.x - 0.8 * c.z;
  CableGeometry<double> g;
  ASSERT_EQ(swivel_pulley_kinematics(c, a, kZero, g), Status::kOk);
  EXPECT_LT(g.psi, 0.0);
  EXPECT_GT(c.radius * (kPi - g.psi), kPi * c.radius);
  const Construction k = construct(c, a);
  EXPECT_NEAR(g.psi, k.psi, 1e-12);
  EXPECT_NEAR(g.length, k.length, 1e-12);
  EXPECT_NEAR(g.n.dot(g.rho), 0.0, 1e-13);
  // The length stays smooth through ψ = 0: its slope along z matches the cable direction.
  const double h = 1e-6;
  CableGeometry<double> gp, gm;
  const Vec3<double> dir = c.z;
  ASSERT_EQ(swivel_pulley_kinematics(c, Vec3<double>(a + h * dir), kZero, gp), Status::kOk);
  ASSERT_EQ(swivel_pulley_kinematics(c, Vec3<double>(a - h * dir), kZero, gm), Status::kOk);
  EXPECT_NEAR((gp.length - gm.length) / (2 * h), g.t.dot(dir), 1e-8);
}

TEST(SwivelPulley, UnreachableAttachmentsAreNamed) {
  const Cable c = paper_cable();
  CableGeometry<double> g;
  // Inside the pulley circle.
  const Vec3<double> inside = c.d + c.radius * c.x + 0.3 * c.radius * c.z;
  EXPECT_EQ(swivel_pulley_kinematics(c, inside, kZero, g), Status::kAttachmentInsidePulley);
  // On the swivel axis: the swivel angle is undefined.
  EXPECT_EQ(swivel_pulley_kinematics(c, Vec3<double>(c.d + 0.5 * c.z), kZero, g), Status::kSingular);
}

TEST(SwivelPulley, LengthScalesWithGeometry) {
  Cable c = paper_cable();
  const Vec3<double> a(0.5, -0.4, -0.3);
  CableGeometry<double> g1, g2;
  ASSERT_EQ(swivel_pulley_kinematics(c, a, kZero, g1), Status::kOk);
  c.d *= 3.0;
  c.radius *= 3.0;
  ASSERT_EQ(swivel_pulley_kinematics(c, Vec3<double>(3.0 * a), kZero, g2), Status::kOk);
  EXPECT_NEAR(g2.length, 3.0 * g1.length, 1e-13);
  EXPECT_NEAR(g2.psi, g1.psi, 1e-13);
  EXPECT_NEAR(swivel_angle(c, g2), swivel_angle(c, g1), 1e-13);
  EXPECT_NEAR(g2.sin_psi, std::sin(g2.psi), 1e-15);
}

TEST(PoseKinematics, NanPoseIsRefused) {
  const Robot robot = test::load_robot("unibo-4cable");
  PoseKinematics<double> kin;
  Vec6<double> zeta = test::pose(1.0, -0.2, -0.1, 0, 0, 0);
  zeta[4] = std::nan("");
  EXPECT_EQ(compute_pose_kinematics(robot, zeta, kin), Status::kNotFinite);
  EXPECT_EQ(kin.n, 0);
}

}  // namespace
}  // namespace cdpr
