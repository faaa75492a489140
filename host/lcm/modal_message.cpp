#include "cdpr/host/lcm/modal_message.hpp"

#include "cdpr/dynamics/equilibrium_analysis.hpp"

namespace cdpr::host {

cdpr::modal_t modal_message(const Robot& robot, const CoordinateSplit& controlled_in, const cdpr::setpoint_t& s) {
  CoordinateSplit controlled = controlled_in;
  if (controlled.n != robot.n) default_controlled_split(robot.n, controlled);
  Vec6<double> pose;
  for (int k = 0; k < 6; ++k) pose[k] = s.pose[k];
  EquilibriumAnalysis a;
  const Status st = analyse_at_controlled(robot, controlled, pose, AnalysisOptions{}, a);
  cdpr::modal_t m{};
  m.utime = s.utime;
  m.status = static_cast<std::int8_t>(st);
  m.stable = st == Status::kOk && a.modal.stable;
  m.n = static_cast<std::int8_t>(robot.n);
  if (st == Status::kOk) {
    for (int k = 0; k < 6; ++k) m.pose[k] = a.pose[k];
    m.free_count = static_cast<std::int8_t>(a.modal.lambda);
    for (int j = 0; j < a.modal.lambda; ++j) m.frequencies_hz[j] = a.modal.frequencies_hz[j];
    for (int i = 0; i < robot.n; ++i) m.tensions[i] = a.tensions[i];
  }
  return m;
}

}  // namespace cdpr::host
