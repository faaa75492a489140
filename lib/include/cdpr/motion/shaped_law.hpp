// The input-shaped motion law u_IS = u * S (eq. 63-64), evaluated analytically online:
// u_IS(t) = Σ A_i u(t − t_i), cost proportional to the number of impulses, no history; and a
// fixed-capacity ring-buffer convolution for references that arrive as a stream of samples.
#pragma once

#include "cdpr/motion/input_shaper.hpp"
#include "cdpr/motion/trapezoidal_law.hpp"
#include "cdpr/status.hpp"

namespace cdpr {

inline constexpr double kNoStop = 1e300;

struct ShapedLaw {
  TrapezoidalLaw law;
  InputShaper shaper;  // one unit impulse at 0 for the unshaped law
  // A shaped stop: the base law u stops at this time (sample_stopped_law) and the shaper spreads
  // the deceleration as it spread the start, so the stop excites the modes as little as the move.
  double stop_at = kNoStop;
  // A jerk-limited base law: the trapezoid averaged over a moving window of jerk_time (s), so each
  // acceleration step becomes a ramp of that length (jerk = acceleration / jerk_time) and no cable
  // acceleration jumps; speed and acceleration peaks are the trapezoid's, the move jerk_time longer.
  // Its effect on a mode of frequency f is |sinc(π f jerk_time)|: jerk_time = 1/f nulls f. 0: the trapezoid.
  double jerk_time = 0.0;
  double duration() const { return stopped_law_end(law, stop_at) + jerk_time + shaper.duration(); }
};

// The base law of a shaped law at t: the (stopped) trapezoid, or its moving average over jerk_time.
LawSample sample_base_law(const ShapedLaw& shaped, double t);

// The identity shaper (one impulse of 1 at t = 0).
InputShaper unit_shaper();

// u_IS(t) = Σ A_i u(t − t_i), with the base law stopped at `stop_at` when set.
LawSample sample_shaped(const ShapedLaw& shaped, double t);
// The same with the acceleration taken at `accel_t` (u and u̇ are continuous, ü jumps at corners:
// an integrator takes ü from inside its step, where it is constant).
LawSample sample_shaped(const ShapedLaw& shaped, double t, double accel_t);

// The corners of u_IS, where ü jumps: t_i + the base law's corners, for every impulse i (with a jerk
// limit, where the jerk jumps: the trapezoid's corners and those plus jerk_time). An integrator that
// cuts its steps there sees a smooth ü in each piece and keeps its order.
// Monotone queries: next(t) is the first corner after t (+∞ when none); O(impulses) per call.
class LawCorners {
 public:
  void init(const ShapedLaw& shaped);
  double next(double t);
  // The corners on either side of t, whatever the queries before: lo ≤ t < hi (−∞, +∞ when none).
  void around(double t, double& lo, double& hi) const;

 private:
  const ShapedLaw* law_ = nullptr;
  double base_[2 * kMaxLawCorners] = {};
  int base_count_ = 0;
  int index_[kMaxImpulses] = {};  // per impulse: its first corner not yet passed
};

// u_IS on the piece between two corners: there it is one cubic (a quadratic without a jerk limit),
// fitted on entering the piece from exact samples and then evaluated in a dozen operations instead
// of a sum over the impulses. The cycle samples the law three times a period; with the band shaper's
// impulses that sum was most of the law's cost. Equal to sample_shaped to rounding.
class ShapedLawPiece {
 public:
  void reset() { valid_ = false; }
  // sample_shaped(shaped, t, accel_t) for the law `corners` was initialised with.
  LawSample sample(const ShapedLaw& shaped, const LawCorners& corners, double t, double accel_t);

 private:
  bool valid_ = false;
  double lo_ = 0.0, hi_ = 0.0, t0_ = 0.0;
  double c_[4] = {};  // u(t0 + τ) = c0 + c1 τ + c2 τ² + c3 τ³
};

// Streamed references: y[k] = Σ A_i x[k − round(t_i/dt)]. Impulse times are rounded to the sample
// period (the rounding is reported); Capacity samples of history bound the shaper's duration.
template <int Capacity>
class StreamShaper {
 public:
  Status init(const InputShaper& shaper, double dt) {
    if (!(dt > 0.0) || validate_shaper(shaper, true) != Status::kOk) return Status::kInvalidArgument;
    max_rounding_ = 0.0;
    for (int i = 0; i < shaper.count; ++i) {
      const double steps = shaper.impulses[i].t / dt;
      const long rounded = static_cast<long>(steps + 0.5);
      if (rounded >= Capacity) return Status::kInvalidArgument;  // longer than the history
      delay_[i] = static_cast<int>(rounded);
      amplitude_[i] = shaper.impulses[i].a;
      const double err = (static_cast<double>(rounded) - steps) * dt;
      max_rounding_ = err * err > max_rounding_ * max_rounding_ ? (err < 0 ? -err : err) : max_rounding_;
    }
    count_ = shaper.count;
    head_ = 0;
    filled_ = false;
    return Status::kOk;
  }
  // Pushes x[k] and returns y[k]; before any history exists the first sample stands for the past.
  double push(double x) {
    if (!filled_) {
      for (int k = 0; k < Capacity; ++k) history_[k] = x;
      filled_ = true;
    }
    head_ = (head_ + 1) % Capacity;
    history_[head_] = x;
    double y = 0.0;
    for (int i = 0; i < count_; ++i) y += amplitude_[i] * history_[(head_ - delay_[i] + Capacity) % Capacity];
    return y;
  }
  double max_rounding() const { return max_rounding_; }  // s

 private:
  double history_[Capacity] = {};
  int delay_[kMaxImpulses] = {};
  double amplitude_[kMaxImpulses] = {};
  int count_ = 0;
  int head_ = 0;
  bool filled_ = false;
  double max_rounding_ = 0.0;
};

}  // namespace cdpr
