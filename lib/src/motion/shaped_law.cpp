#include "cdpr/motion/shaped_law.hpp"

#include <cmath>

namespace cdpr {

InputShaper unit_shaper() {
  InputShaper s;
  s.count = 1;
  s.impulses[0] = Impulse{0.0, 1.0};
  return s;
}

LawSample sample_base_law(const ShapedLaw& shaped, double t) {
  const double tj = shaped.jerk_time;
  if (!(tj > 0.0)) return sample_stopped_law(shaped.law, shaped.stop_at, t);
  // The moving average over [t − tj, t]: (P(t) − P(t − tj))/tj, and its derivatives by the same rule.
  const LawSample now = sample_stopped_law(shaped.law, shaped.stop_at, t);
  const LawSample then = sample_stopped_law(shaped.law, shaped.stop_at, t - tj);
  LawSample s;
  s.u =
      (integral_stopped_law(shaped.law, shaped.stop_at, t) - integral_stopped_law(shaped.law, shaped.stop_at, t - tj)) /
      tj;
  s.du = (now.u - then.u) / tj;
  s.ddu = (now.du - then.du) / tj;
  return s;
}

LawSample sample_shaped(const ShapedLaw& shaped, double t, double accel_t) {
  LawSample out;
  for (int i = 0; i < shaped.shaper.count; ++i) {
    const Impulse& p = shaped.shaper.impulses[i];
    const LawSample s = sample_base_law(shaped, t - p.t);
    out.u += p.a * s.u;
    out.du += p.a * s.du;
    out.ddu += p.a * (accel_t == t ? s.ddu : sample_base_law(shaped, accel_t - p.t).ddu);
  }
  return out;
}

void LawCorners::init(const ShapedLaw& shaped) {
  law_ = &shaped;
  double plain[kMaxLawCorners];
  const int count = law_corners(shaped.law, shaped.stop_at, plain);
  const double tj = shaped.jerk_time > 0.0 ? shaped.jerk_time : 0.0;
  if (tj == 0.0) {
    for (int k = 0; k < count; ++k) base_[k] = plain[k];
    base_count_ = count;
  } else {
    // Merge the corners and the corners + tj (both ascending).
    int a = 0, b = 0;
    base_count_ = 0;
    while (a < count || b < count) {
      const bool take_a = b >= count || (a < count && plain[a] <= plain[b] + tj);
      base_[base_count_++] = take_a ? plain[a++] : plain[b++] + tj;
    }
  }
  for (int i = 0; i < kMaxImpulses; ++i) index_[i] = 0;
}

double LawCorners::next(double t) {
  constexpr double kSame = 1e-12;  // s: a corner this close to t is t itself
  double best = kNoStop;
  if (!law_) return best;
  for (int i = 0; i < law_->shaper.count; ++i) {
    const double ti = law_->shaper.impulses[i].t;
    while (index_[i] < base_count_ && ti + base_[index_[i]] <= t + kSame) ++index_[i];
    if (index_[i] < base_count_) {
      const double c = ti + base_[index_[i]];
      if (c < best) best = c;
    }
  }
  return best;
}

void LawCorners::around(double t, double& lo, double& hi) const {
  lo = -kNoStop;
  hi = kNoStop;
  if (!law_) return;
  for (int i = 0; i < law_->shaper.count; ++i) {
    for (int k = 0; k < base_count_; ++k) {
      const double c = law_->shaper.impulses[i].t + base_[k];
      if (c <= t) {
        if (c > lo) lo = c;
      } else if (c < hi) {
        hi = c;
      }
    }
  }
}

LawSample ShapedLawPiece::sample(const ShapedLaw& shaped, const LawCorners& corners, double t, double accel_t) {
  if (!valid_ || !(accel_t >= lo_ && accel_t < hi_)) {
    corners.around(accel_t, lo_, hi_);
    // Inside the piece ü is linear: its slope from a second exact sample there (a finite piece's
    // middle, or a second away in an unbounded one).
    t0_ = accel_t;
    double t_jerk = t0_ + 1.0;  // unbounded above
    if (hi_ < kNoStop && lo_ > -kNoStop)
      t_jerk = hi_ - t0_ > t0_ - lo_ ? 0.5 * (t0_ + hi_) : 0.5 * (lo_ + t0_);  // toward the farther end
    else if (hi_ < kNoStop)
      t_jerk = t0_ - 1.0;  // unbounded below
    if (!(std::fabs(t_jerk - t0_) > 1e-9)) {
      valid_ = false;  // a piece too short to fit: sampled exactly
      return sample_shaped(shaped, t, accel_t);
    }
    const LawSample s0 = sample_shaped(shaped, t0_);
    const double jerk = (sample_shaped(shaped, t_jerk).ddu - s0.ddu) / (t_jerk - t0_);
    c_[0] = s0.u;
    c_[1] = s0.du;
    c_[2] = 0.5 * s0.ddu;
    c_[3] = jerk / 6.0;
    valid_ = true;
  }
  if (!(t >= lo_ && t <= hi_)) return sample_shaped(shaped, t, accel_t);  // t in another piece
  const double tau = t - t0_, ta = accel_t - t0_;
  LawSample s;
  s.u = c_[0] + tau * (c_[1] + tau * (c_[2] + tau * c_[3]));
  s.du = c_[1] + tau * (2.0 * c_[2] + tau * 3.0 * c_[3]);
  s.ddu = 2.0 * c_[2] + ta * 6.0 * c_[3];
  return s;
}

LawSample sample_shaped(const ShapedLaw& shaped, double t) {
  return sample_shaped(shaped, t, t);
}

}  // namespace cdpr
