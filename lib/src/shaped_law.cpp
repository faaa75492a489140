#include "cdpr/motion/shaped_law.hpp"

namespace cdpr {

InputShaper unit_shaper() {
  InputShaper s;
  s.count = 1;
  s.impulses[0] = Impulse{0.0, 1.0};
  return s;
}

LawSample sample_shaped(const ShapedLaw& shaped, double t, double accel_t) {
  LawSample out;
  for (int i = 0; i < shaped.shaper.count; ++i) {
    const Impulse& p = shaped.shaper.impulses[i];
    const LawSample s = sample_stopped_law(shaped.law, shaped.stop_at, t - p.t);
    out.u += p.a * s.u;
    out.du += p.a * s.du;
    out.ddu += p.a * (accel_t == t ? s.ddu : sample_stopped_law(shaped.law, shaped.stop_at, accel_t - p.t).ddu);
  }
  return out;
}

void LawCorners::init(const ShapedLaw& shaped) {
  law_ = &shaped;
  base_count_ = law_corners(shaped.law, shaped.stop_at, base_);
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

LawSample sample_shaped(const ShapedLaw& shaped, double t) { return sample_shaped(shaped, t, t); }

}  // namespace cdpr
