#include "cdpr/motion/shaped_law.hpp"

namespace cdpr {

InputShaper unit_shaper() {
  InputShaper s;
  s.count = 1;
  s.impulses[0] = Impulse{0.0, 1.0};
  return s;
}

LawSample sample_shaped(const ShapedLaw& shaped, double t) {
  LawSample out;
  for (int i = 0; i < shaped.shaper.count; ++i) {
    const Impulse& p = shaped.shaper.impulses[i];
    const LawSample s = sample_law(shaped.law, t - p.t);
    out.u += p.a * s.u;
    out.du += p.a * s.du;
    out.ddu += p.a * s.ddu;
  }
  return out;
}

}  // namespace cdpr
