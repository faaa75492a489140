// The parameters that identification fits, in tiers a user chooses, and how they make a robot: the
// same RobotT<S> the model uses, for S = double and S = ceres::Jet, so one implementation of every
// equation serves the fit.
//   com          P→G in the platform frame (3)
//   inertia      ᴾI_G = L Lᵀ with L lower-triangular, diagonal > 0 (6: SPD by construction)
//   gravity      the direction u of g (3, on the unit sphere: ceres::SphereManifold); |g| kept
//   mass         m (1): not observable from lengths and frequencies (it scales with the inertia)
//   offsets      δ_i added to every measured length of cable i (n): the encoder zero's error
//   attachments  ᴾa′_i (3n)
//   pulleys      D_i (3n; the pulley frames are kept)
//   radii        r_i (n)
#pragma once

#include <string>
#include <vector>

#include "cdpr/host/error.hpp"
#include "cdpr/model/robot.hpp"

namespace cdpr::host {

enum class Tier { kCom, kInertia, kGravity, kMass, kOffsets, kAttachments, kPulleys, kRadii };

const char* tier_name(Tier t);
// "com,inertia,gravity,offsets" → tiers; kInvalidArgument naming an unknown tier.
Result<std::vector<Tier>> parse_tiers(const std::string& list);

struct ParameterLayout {
  std::vector<Tier> tiers;        // one Ceres parameter block each, in this order
  std::vector<int> offset, size;  // per block, into the flat vector
  int total = 0;
  int cables = 0;                  // the robot file's cables
  std::vector<std::string> names;  // per flat entry: "com.x", "inertia.L10", "offset.2", ...
  int block(Tier t) const;         // −1 when not fitted
};

ParameterLayout make_layout(const Robot& robot, const std::vector<Tier>& tiers);
// The flat vector at the robot's own values (offsets 0).
std::vector<double> initial_parameters(const Robot& robot, const ParameterLayout& layout);

// The robot (every cable of the file) and the length offsets (one per cable) at `flat`.
template <class S>
void apply_parameters(const Robot& base, const ParameterLayout& L, const S* flat, RobotT<S>& robot, S* offsets) {
  robot = base.template cast<S>();
  for (int i = 0; i < base.n; ++i) offsets[i] = S(0);
  for (std::size_t b = 0; b < L.tiers.size(); ++b) {
    const S* p = flat + L.offset[b];
    switch (L.tiers[b]) {
      case Tier::kCom:
        robot.com = Vec3<S>(p[0], p[1], p[2]);
        break;
      case Tier::kInertia: {
        Mat3<S> Lc = Mat3<S>::Zero();
        Lc(0, 0) = p[0];
        Lc(1, 0) = p[1];
        Lc(1, 1) = p[2];
        Lc(2, 0) = p[3];
        Lc(2, 1) = p[4];
        Lc(2, 2) = p[5];
        robot.inertia_com = Lc * Lc.transpose();
        break;
      }
      case Tier::kGravity: {
        using std::sqrt;
        const Vec3<S> u(p[0], p[1], p[2]);
        robot.gravity = S(base.gravity.norm()) * u / sqrt(u.squaredNorm());
        break;
      }
      case Tier::kMass:
        robot.mass = p[0];
        break;
      case Tier::kOffsets:
        for (int i = 0; i < base.n; ++i) offsets[i] = p[i];
        break;
      case Tier::kAttachments:
        for (int i = 0; i < base.n; ++i) robot.cables[i].attachment = Vec3<S>(p[3 * i], p[3 * i + 1], p[3 * i + 2]);
        break;
      case Tier::kPulleys:
        for (int i = 0; i < base.n; ++i) robot.cables[i].d = Vec3<S>(p[3 * i], p[3 * i + 1], p[3 * i + 2]);
        break;
      case Tier::kRadii:
        for (int i = 0; i < base.n; ++i) robot.cables[i].radius = p[i];
        break;
    }
  }
}

// The identified robot as a robot file would hold it: offsets go into each winch's length_offset
// (the length at zero counts), so that lengths measured through the corrected map are true ones.
Robot identified_robot(const Robot& base, const ParameterLayout& layout, const std::vector<double>& flat,
                       std::vector<double>& offsets);

}  // namespace cdpr::host
