#include "cdpr/host/identification/parameters.hpp"

#include <sstream>

#include <fmt/format.h>

namespace cdpr::host {

const char* tier_name(Tier t) {
  switch (t) {
    case Tier::kCom:
      return "com";
    case Tier::kInertia:
      return "inertia";
    case Tier::kGravity:
      return "gravity";
    case Tier::kMass:
      return "mass";
    case Tier::kOffsets:
      return "offsets";
    case Tier::kAttachments:
      return "attachments";
    case Tier::kPulleys:
      return "pulleys";
    case Tier::kRadii:
      return "radii";
  }
  return "?";
}

Result<std::vector<Tier>> parse_tiers(const std::string& list) {
  static const Tier all[] = {Tier::kCom,     Tier::kInertia,     Tier::kGravity, Tier::kMass,
                             Tier::kOffsets, Tier::kAttachments, Tier::kPulleys, Tier::kRadii};
  std::vector<Tier> tiers;
  std::stringstream ss(list);
  std::string item;
  while (std::getline(ss, item, ',')) {
    if (item.empty()) continue;
    bool found = false;
    for (Tier t : all)
      if (item == tier_name(t)) {
        found = true;
        bool dup = false;
        for (Tier u : tiers) dup = dup || u == t;
        if (!dup) tiers.push_back(t);
      }
    if (!found)
      return make_error(Status::kInvalidArgument,
                        fmt::format("--params: unknown tier '{}' (com, inertia, gravity, mass, offsets, attachments, "
                                    "pulleys, radii)",
                                    item));
  }
  if (tiers.empty()) return make_error(Status::kInvalidArgument, "--params: no tier");
  return tiers;
}

int ParameterLayout::block(Tier t) const {
  for (std::size_t b = 0; b < tiers.size(); ++b)
    if (tiers[b] == t) return static_cast<int>(b);
  return -1;
}

ParameterLayout make_layout(const Robot& robot, const std::vector<Tier>& tiers) {
  ParameterLayout L;
  L.tiers = tiers;
  L.cables = robot.n;
  static const char* xyz[] = {"x", "y", "z"};
  for (Tier t : tiers) {
    L.offset.push_back(L.total);
    int size = 0;
    switch (t) {
      case Tier::kCom:
        size = 3;
        for (auto a : xyz) L.names.push_back(fmt::format("com.{}", a));
        break;
      case Tier::kInertia:
        size = 6;
        for (auto n : {"L00", "L10", "L11", "L20", "L21", "L22"}) L.names.push_back(fmt::format("inertia.{}", n));
        break;
      case Tier::kGravity:
        size = 3;
        for (auto a : xyz) L.names.push_back(fmt::format("gravity.u{}", a));
        break;
      case Tier::kMass:
        size = 1;
        L.names.push_back("mass");
        break;
      case Tier::kOffsets:
        size = robot.n;
        for (int i = 0; i < robot.n; ++i) L.names.push_back(fmt::format("offset.{}", robot.cables[i].name));
        break;
      case Tier::kAttachments:
        size = 3 * robot.n;
        for (int i = 0; i < robot.n; ++i)
          for (auto a : xyz) L.names.push_back(fmt::format("attachment.{}.{}", robot.cables[i].name, a));
        break;
      case Tier::kPulleys:
        size = 3 * robot.n;
        for (int i = 0; i < robot.n; ++i)
          for (auto a : xyz) L.names.push_back(fmt::format("pulley.{}.{}", robot.cables[i].name, a));
        break;
      case Tier::kRadii:
        size = robot.n;
        for (int i = 0; i < robot.n; ++i) L.names.push_back(fmt::format("radius.{}", robot.cables[i].name));
        break;
    }
    L.size.push_back(size);
    L.total += size;
  }
  return L;
}

std::vector<double> initial_parameters(const Robot& robot, const ParameterLayout& L) {
  std::vector<double> p(L.total, 0.0);
  for (std::size_t b = 0; b < L.tiers.size(); ++b) {
    double* q = p.data() + L.offset[b];
    switch (L.tiers[b]) {
      case Tier::kCom:
        for (int a = 0; a < 3; ++a) q[a] = robot.com[a];
        break;
      case Tier::kInertia: {
        const Eigen::LLT<Eigen::Matrix3d> llt(robot.inertia_com);
        const Eigen::Matrix3d Lc = llt.matrixL();
        q[0] = Lc(0, 0);
        q[1] = Lc(1, 0);
        q[2] = Lc(1, 1);
        q[3] = Lc(2, 0);
        q[4] = Lc(2, 1);
        q[5] = Lc(2, 2);
        break;
      }
      case Tier::kGravity: {
        const Vec3<double> u = robot.gravity.normalized();
        for (int a = 0; a < 3; ++a) q[a] = u[a];
        break;
      }
      case Tier::kMass:
        q[0] = robot.mass;
        break;
      case Tier::kOffsets:
        break;
      case Tier::kAttachments:
        for (int i = 0; i < robot.n; ++i)
          for (int a = 0; a < 3; ++a) q[3 * i + a] = robot.cables[i].attachment[a];
        break;
      case Tier::kPulleys:
        for (int i = 0; i < robot.n; ++i)
          for (int a = 0; a < 3; ++a) q[3 * i + a] = robot.cables[i].d[a];
        break;
      case Tier::kRadii:
        for (int i = 0; i < robot.n; ++i) q[i] = robot.cables[i].radius;
        break;
    }
  }
  return p;
}

Robot identified_robot(const Robot& base, const ParameterLayout& L, const std::vector<double>& flat,
                       std::vector<double>& offsets) {
  Robot r;
  offsets.assign(base.n, 0.0);
  apply_parameters<double>(base, L, flat.data(), r, offsets.data());
  for (int i = 0; i < base.n; ++i) r.cables[i].winch.length_offset += offsets[i];
  return r;
}

}  // namespace cdpr::host
