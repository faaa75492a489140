#include "cdpr/host/sim/drive_simulator.hpp"

#include <cmath>

namespace cdpr::host {

Error DriveSimulator::init(const std::vector<VirtualDriveConfig>& drives, const std::vector<bus::WinchMap>& maps,
                           const PortFactory& open) {
  drives_.clear();
  ports_.clear();
  maps_.clear();
  if (drives.size() != maps.size()) return make_error(Status::kInvalidArgument, "one winch map per drive is needed");
  drives_.reserve(drives.size());
  for (size_t i = 0; i < drives.size(); ++i) {
    Result<std::unique_ptr<CanPort>> port = open();
    if (!port) return make_error(port.error().status, "drive " + std::to_string(i + 1) + ": " + port.error().message);
    drives_.emplace_back(drives[i]);
    ports_.push_back(std::move(port).value());
    maps_.push_back(maps[i]);
  }
  return Error::ok();
}

Error DriveSimulator::init(const Robot& robot, const VecN<double>& lengths, const PortFactory& open,
                           const SimulatedDriveSettings& settings) {
  if (lengths.size() != robot.n) return make_error(Status::kInvalidArgument, "one initial length per cable is needed");
  std::vector<VirtualDriveConfig> drives;
  std::vector<bus::WinchMap> maps;
  for (int i = 0; i < robot.n; ++i) {
    bus::WinchMap map{robot.cables[i].winch, {}};
    std::int32_t counts = 0;
    if (map.to_counts(lengths[i], counts) != Status::kOk)
      return make_error(Status::kOutOfRange, std::string("cable ") + robot.cables[i].name +
                                                 ": its length has no drive counts (winch settings)");
    VirtualDriveConfig dc;
    dc.node = static_cast<std::uint8_t>(robot.cables[i].winch.node_id);
    dc.initial_counts = counts;
    dc.max_counts_per_s = settings.max_speed * std::fabs(map.counts_per_metre());
    dc.time_constant_s = settings.time_constant_s;
    const WinchParams& w = robot.cables[i].winch;
    dc.torque_per_newton = w.drum_radius / w.gear_ratio;
    dc.counts_per_rev = w.counts_per_rev;
    dc.length_sign = w.sign;
    dc.rated_torque = settings.torque.rated_torque;
    dc.coulomb_friction = settings.torque.coulomb_friction;
    dc.viscous_friction = settings.torque.viscous_friction;
    dc.torque_noise = settings.torque.torque_noise;
    drives.push_back(dc);
    maps.push_back(map);
  }
  return init(drives, maps, open);
}

void DriveSimulator::process(std::uint64_t now_us) {
  for (size_t i = 0; i < drives_.size(); ++i) {
    rx_.clear();
    ports_[i]->receive(rx_);
    tx_.clear();
    drives_[i].process(now_us, rx_.frames, rx_.count, tx_);
    for (int k = 0; k < tx_.count; ++k) ports_[i]->send(tx_.frames[k]);
  }
}

double DriveSimulator::length(int i) const {
  const bus::WinchMap& m = maps_[static_cast<size_t>(i)];
  return m.params.length_offset + drives_[static_cast<size_t>(i)].position_counts() / m.counts_per_metre();
}

}  // namespace cdpr::host
