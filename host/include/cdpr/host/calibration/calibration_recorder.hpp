// The calibration's records, taken in the control loop: after each excitation (the unshaped move of a
// calibration pose) every drive's torque actual (0x6077, per mille of its rated torque, from TPDO1)
// and position (as a cable length through the controller's winch map) at every cycle, for the
// record's duration; the next goal waits until it is over. Storage is allocated before the loop
// (start()): the cycle only writes into it. Progress lines go to the loop's line sink (the control
// thread never prints) or, without one, to stderr at once.
#pragma once

#include <cstdint>
#include <vector>

#include <Eigen/Core>

#include "cdpr/host/app/run_setup.hpp"
#include "cdpr/host/app/runner.hpp"

namespace cdpr::host {

// One pose's record: time (s, the program's clock), per drive torque (‰) and cable length (m).
struct PoseRecord {
  int pose = -1;
  std::vector<double> t;
  Eigen::MatrixXd torque, lengths;  // samples × cables
};

class CalibrationRecorder final : public RunHooks {
 public:
  // `setup`'s moves tagged with a calibration pose (GoalSpec::tag) are the calibration's: the shaped
  // approach and, unshaped, the excitation after which the record runs for the move's hold.
  CalibrationRecorder(const RunSetup& setup, const control::WinchController& controller, int poses, LineSink* lines);
  void on_event(double t, const control::Event& e) override;
  void after_process(double t) override;
  bool may_submit(double t) override;
  void submitted(std::size_t k, double t) override;

  int recorded() const { return recorded_; }  // poses whose record is complete
  // The complete records (after the loop).
  std::vector<PoseRecord> records() const;
  // N·m per drive: the rated torque (0x6076) the master read at bring-up, 0 where it is unknown.
  std::vector<double> rated_torques() const;

 private:
  void say(double t, const char* text);

  const RunSetup& setup_;
  const control::WinchController& controller_;
  LineSink* lines_;
  int n_ = 0, poses_ = 0, stride_ = 0, per_pose_ = 0;
  std::vector<double> data_;  // poses × per_pose_ × stride_ (t, torques, lengths)
  std::vector<int> count_;    // samples per pose
  const PreparedMove* current_ = nullptr;
  double completed_ = -1.0, window_end_ = -1.0;
  bool recording_ = false;
  int recorded_ = 0;
};

}  // namespace cdpr::host
