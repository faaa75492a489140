// The robot description: a plain struct, constant during the control cycle (Pinocchio's "Model").
// Templated on the scalar so that identification can carry Ceres Jets through the same equations;
// `cast<T>()` converts. Everything is in SI units in the world frame unless said otherwise.
#pragma once

#include "cdpr/capacity.hpp"
#include "cdpr/model/rotation.hpp"
#include "cdpr/status.hpp"
#include "cdpr/winch/winch_params.hpp"  // each cable's winch

namespace cdpr {

inline constexpr int kNameCapacity = 32;

template <class S>
struct CableT {
  char name[kNameCapacity] = {};
  Vec3<S> d = Vec3<S>::Zero();   // entry point D on the swivel axis, world frame
  S radius = S(0.025);           // pulley radius r
  Vec3<S> x = Vec3<S>::UnitX();  // pulley frame; z is the swivel axis, the incoming cable
  Vec3<S> y = Vec3<S>::UnitY();  //   runs along +z at D
  Vec3<S> z = Vec3<S>::UnitZ();
  Vec3<S> attachment = Vec3<S>::Zero();  // P→A_i in the platform frame (ᴾa′_i)
  // The cable itself (issue 37). μ: kg per metre of unstretched cable; 0 is the paper's massless,
  // straight cable, and every model result is then the paper's. EA: axial stiffness E·A (N); 0 = not
  // given (the model's cables are inextensible; the plant's EA then defaults to its own, 1e5 N).
  S mass_per_length = S(0);
  S ea = S(0);
  WinchParams winch;

  template <class T>
  CableT<T> cast() const {
    CableT<T> c;
    for (int k = 0; k < kNameCapacity; ++k) c.name[k] = name[k];
    c.d = d.template cast<T>();
    c.radius = T(radius);
    c.x = x.template cast<T>();
    c.y = y.template cast<T>();
    c.z = z.template cast<T>();
    c.attachment = attachment.template cast<T>();
    c.mass_per_length = T(mass_per_length);
    c.ea = T(ea);
    c.winch = winch;
    return c;
  }
};

// External wrench besides gravity: a world-fixed force φ applied at a platform-fixed point Q and a
// world-fixed moment μ (eq. 25). With these choices F of eq. (39) vanishes.
template <class S>
struct ExternalWrenchT {
  Vec3<S> force = Vec3<S>::Zero();   // world frame
  Vec3<S> point = Vec3<S>::Zero();   // P→Q in the platform frame
  Vec3<S> moment = Vec3<S>::Zero();  // world frame
};

template <class S>
struct RobotT {
  char name[kNameCapacity] = {};
  int n = 0;  // number of cables, 2..5
  CableT<S> cables[kMaxCables];
  S mass = S(1);                                    // kg
  Mat3<S> inertia_com = Mat3<S>::Identity();        // about G, platform frame (ᴾI_G)
  Vec3<S> com = Vec3<S>::Zero();                    // P→G in the platform frame (ᴾs′)
  Vec3<S> gravity = Vec3<S>(S(0), S(0), S(-9.81));  // m/s², world frame
  ExternalWrenchT<S> wrench;
  AngleConvention angles = AngleConvention::kXyz;  // meaning of ε in every pose

  int free_count() const { return 6 - n; }  // λ
  // Whether any cable weighs something (then the catenary statics apply, statics/elastic_catenary.hpp).
  bool heavy_cables() const {
    for (int i = 0; i < n; ++i)
      if (cables[i].mass_per_length > S(0)) return true;
    return false;
  }

  template <class T>
  RobotT<T> cast() const {
    RobotT<T> r;
    for (int k = 0; k < kNameCapacity; ++k) r.name[k] = name[k];
    r.n = n;
    for (int i = 0; i < kMaxCables; ++i) r.cables[i] = cables[i].template cast<T>();
    r.mass = T(mass);
    r.inertia_com = inertia_com.template cast<T>();
    r.com = com.template cast<T>();
    r.gravity = gravity.template cast<T>();
    r.wrench.force = wrench.force.template cast<T>();
    r.wrench.point = wrench.point.template cast<T>();
    r.wrench.moment = wrench.moment.template cast<T>();
    r.angles = angles;
    return r;
  }
};

// The robot with only the cables at `indices` (in that order; 0-based into `full`), the platform,
// gravity and wrench unchanged: the real experiments attach 4, 3 or 2 of one robot's cables.
// kInvalidArgument for a count outside 2..5, an index out of range or a repeated one.
template <class S>
Status select_cables(const RobotT<S>& full, const int* indices, int count, RobotT<S>& out) {
  if (count < 2 || count > kMaxCables) return Status::kInvalidArgument;
  for (int k = 0; k < count; ++k) {
    if (indices[k] < 0 || indices[k] >= full.n) return Status::kInvalidArgument;
    for (int m = 0; m < k; ++m)
      if (indices[m] == indices[k]) return Status::kInvalidArgument;
  }
  RobotT<S> r = full;
  r.n = count;
  for (int k = 0; k < count; ++k) r.cables[k] = full.cables[indices[k]];
  for (int k = count; k < kMaxCables; ++k) r.cables[k] = CableT<S>{};
  out = r;
  return Status::kOk;
}

using Cable = CableT<double>;
using Robot = RobotT<double>;

// What is wrong with a robot: `cable` is the cable's index (-1: not a cable's field), `key` the
// field's name as in the robot file (e.g. "pulley.z"), `reason` a sentence.
struct RobotError {
  Status status = Status::kOk;
  int cable = -1;
  const char* key = "";
  const char* reason = "";
  bool ok() const { return status == Status::kOk; }
};

// Checks everything the equations rely on: 2 ≤ n ≤ 5, finite numbers, m > 0, a symmetric positive
// definite and physically realisable inertia, orthonormal right-handed pulley frames, r > 0, distinct
// pulleys and attachment points, and sane winch parameters with unique node ids; and the physical
// plausibility bounds below (issue 20: a number no cable robot of this kind has is a typo, refused at
// load naming the bound, not a failure later for an unrelated reason).
RobotError validate_robot(const Robot& robot);

// The plausibility bounds (SI). A file beyond one is refused; the host warns earlier, on scales that
// are possible but suspicious (a file in millimetres, a mass in grams).
struct RobotBounds {
  static constexpr double kMaxMass = 1e4;               // kg (10 t)
  static constexpr double kMaxInertia = 1e5;            // kg m^2, the largest principal moment
  static constexpr double kMaxGravity = 100.0;          // m/s^2
  static constexpr double kMaxPulleyDistance = 1000.0;  // m, |d| from the world origin
  static constexpr double kMaxAttachment = 1000.0;      // m, |P->A| and |P->G|
  static constexpr double kMinRadius = 1e-4;            // m, pulleys and drums (0.1 mm)
  static constexpr double kMaxRadius = 5.0;             // m
  static constexpr double kMinGearRatio = 1e-3;
  static constexpr double kMaxGearRatio = 1e4;
  static constexpr int kMaxCountsPerRev = 1 << 30;
  static constexpr double kMaxLengthOffset = 1000.0;  // m
  static constexpr double kMaxMassPerLength = 100.0;  // kg/m (a 120 mm steel wire rope is about 60)
  static constexpr double kMaxEa = 1e11;              // N (a steel bar of 0.7 m diameter)
  // A following-error window wider than this share of the cable's range (its pulley's distance to the
  // farthest other pulley) switches following-error supervision off in effect.
  static constexpr double kMaxFollowingShare = 0.1;
};

}  // namespace cdpr
