#include "cdpr/host/calibration/calibration_recorder.hpp"

#include <cmath>
#include <cstdio>

#include "cdpr/bus/cia402.hpp"

namespace cdpr::host {

CalibrationRecorder::CalibrationRecorder(const RunSetup& setup, const control::WinchController& controller, int poses,
                                         LineSink* lines)
    : setup_(setup), controller_(controller), lines_(lines), n_(setup.robot().n), poses_(poses) {
  stride_ = 1 + 2 * n_;
  double longest = 0.0;
  for (const auto& m : setup.moves)
    if (m->tag >= 0 && m->unshaped) longest = std::fmax(longest, m->hold);
  per_pose_ = static_cast<int>(std::ceil(longest / setup.period())) + 4;
  data_.assign(static_cast<std::size_t>(poses_) * per_pose_ * stride_, 0.0);
  count_.assign(poses_, 0);
}

void CalibrationRecorder::say(double t, const char* text) {
  if (lines_)
    lines_->line(t, text);
  else
    std::fprintf(stderr, "[%9.3f s] %s\n", t, text);
}

void CalibrationRecorder::submitted(std::size_t k, double t) {
  current_ = setup_.moves[k].get();
  completed_ = window_end_ = -1.0;
  recording_ = false;
  if (current_->tag < 0 || current_->unshaped) return;
  char b[160];
  const Vec6<double>& g = current_->record.plan.goal;
  std::snprintf(b, sizeof b, "calibration: pose %d of %d: to %.3f %.3f %.3f (%.3f s), then the excitation",
                current_->tag + 1, poses_, g[0], g[1], g[2], current_->record.plan.motion.duration());
  say(t, b);
}

void CalibrationRecorder::on_event(double t, const control::Event& e) {
  if (!current_ || e.code != control::EventCode::kMoveCompleted || completed_ >= 0) return;
  completed_ = t;
  window_end_ = t + (current_->hold >= 0 ? current_->hold : setup_.defaults.hold_time);
  recording_ = current_->tag >= 0 && current_->tag < poses_ && current_->unshaped;
  if (recording_) count_[current_->tag] = 0;
}

void CalibrationRecorder::after_process(double t) {
  if (!recording_) return;
  const int pose = current_->tag;
  if (t > window_end_ || count_[pose] >= per_pose_) {
    recording_ = false;
    ++recorded_;
    char b[128];
    std::snprintf(b, sizeof b, "calibration: pose %d of %d recorded (%d samples, %.1f s)", pose + 1, poses_,
                  count_[pose], t - completed_);
    say(t, b);
    return;
  }
  double* row = &data_[(static_cast<std::size_t>(pose) * per_pose_ + count_[pose]) * stride_];
  const bus::DriveMaster& m = controller_.master();
  row[0] = t;
  for (int i = 0; i < n_; ++i) {
    row[1 + i] = m.drive(i).torque_permille;
    row[1 + n_ + i] = m.actual_length(i);
  }
  ++count_[pose];
}

bool CalibrationRecorder::may_submit(double t) {
  return !current_ || (completed_ >= 0 && t > window_end_);
}

std::vector<double> CalibrationRecorder::rated_torques() const {
  std::vector<double> out(n_, 0.0);
  for (int i = 0; i < n_; ++i)
    out[i] = 1e-3 * controller_.master().configuration(i).read_value(bus::object::kRatedTorque, 0);  // mN·m
  return out;
}

std::vector<PoseRecord> CalibrationRecorder::records() const {
  std::vector<PoseRecord> out;
  for (int p = 0; p < poses_; ++p) {
    const int c = count_[p];
    if (c == 0) continue;
    PoseRecord r;
    r.pose = p;
    r.t.resize(c);
    r.torque.resize(c, n_);
    r.lengths.resize(c, n_);
    for (int k = 0; k < c; ++k) {
      const double* row = &data_[(static_cast<std::size_t>(p) * per_pose_ + k) * stride_];
      r.t[k] = row[0];
      for (int i = 0; i < n_; ++i) {
        r.torque(k, i) = row[1 + i];
        r.lengths(k, i) = row[1 + n_ + i];
      }
    }
    out.push_back(std::move(r));
  }
  return out;
}

}  // namespace cdpr::host
