#include "cdpr/motion/shaped_law.hpp"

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

LawSample sample_shaped(const ShapedLaw& shaped, double t) {
  return sample_shaped(shaped, t, t);
}

}  // namespace cdpr
