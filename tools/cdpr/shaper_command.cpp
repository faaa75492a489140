// cdpr shaper: design an input shaper and print its impulses, duration and residual curve.
#include <algorithm>
#include <cstdio>
#include <memory>

#include <fmt/format.h>

#include "cdpr/motion/input_shaper.hpp"
#include "cli_common.hpp"
#include "commands.hpp"

namespace cdpr::cli {
namespace {

struct ShaperOptions {
  std::vector<double> freqs, band;
  double zeta = 0.0, v_tol = 0.05;
  std::string type;
  Output out;
};

int run(const ShaperOptions& o) {
  if (o.freqs.empty() && o.band.empty()) return fail(o.out, invalid("give --freqs or --band"));
  std::vector<double> f = o.freqs.empty() ? o.band : o.freqs;
  std::sort(f.begin(), f.end());
  const std::string type = !o.type.empty() ? o.type : (o.band.empty() ? (f.size() >= 2 ? "multi" : "zv") : "band");
  ShaperKind t;
  if (!parse_shaper_kind(type.c_str(), t))
    return fail(o.out, invalid("--type: unknown kind '" + type + "' (" + shaper_kind_list() + ")"));
  InputShaper s;
  Status st = Status::kOk;
  if (!is_single_mode(t)) {
    if (t == ShaperKind::kMulti && f.size() < 2)
      return fail(o.out, invalid("multi needs at least two frequencies (f_min, f_max)"));
    st = design_band_shaper(t, f.front(), f.back(), o.zeta, o.v_tol, s);
  } else {
    // One shaper per frequency, convolved: every listed mode is cancelled.
    for (size_t k = 0; k < f.size() && st == Status::kOk; ++k) {
      InputShaper one;
      st = design_shaper(t, f[k], o.zeta, o.v_tol, one);
      if (st == Status::kOk) st = k == 0 ? (s = one, Status::kOk) : convolve_shapers(InputShaper(s), one, s);
    }
  }
  if (st != Status::kOk) return fail(o.out, st, "shaper design");
  const double lo = f.front(), hi = f.back();
  double worst = 0.0;
  for (int j = 0; j <= 200; ++j) worst = std::max(worst, residual_vibration(s, lo + (hi - lo) * j / 200.0, o.zeta));
  if (o.out.json) {
    nlohmann::json j;
    j["status"] = "ok";
    j["type"] = type;
    nlohmann::json imp = nlohmann::json::array();
    for (int i = 0; i < s.count; ++i) imp.push_back({{"t", s.impulses[i].t}, {"a", s.impulses[i].a}});
    j["impulses"] = imp;
    j["duration"] = s.duration();
    j["max_residual"] = worst;
    nlohmann::json curve = nlohmann::json::array();
    for (int k = 0; k <= 100; ++k) {
      const double fk = 0.5 * lo + (1.5 * hi - 0.5 * lo) * k / 100.0;
      curve.push_back({{"f", fk}, {"residual", residual_vibration(s, fk, o.zeta)}});
    }
    j["residual_curve"] = curve;
    std::printf("%s\n", j.dump(2).c_str());
  } else {
    std::printf("%s shaper, %d impulses, duration %.4f s; worst residual over [%.3f, %.3f] Hz: %.2f%%\n", type.c_str(),
                s.count, s.duration(), lo, hi, 100.0 * worst);
    for (int i = 0; i < s.count; ++i) std::printf("  t = %.5f s   A = %.5f\n", s.impulses[i].t, s.impulses[i].a);
  }
  return 0;
}

}  // namespace

void add_shaper_command(CLI::App& app, int& exit_code) {
  auto o = std::make_shared<ShaperOptions>();
  CLI::App* cmd = app.add_subcommand("shaper", "design an input shaper");
  auto* freqs = cmd->add_option("--freqs", o->freqs, "mode frequencies (Hz)")->expected(1, 16)->type_name("F1 .. Fk");
  auto* band = cmd->add_option("--band", o->band, "f_min f_max (Hz)")->expected(2);
  freqs->excludes(band);
  cmd->add_option("--damping", o->zeta, "damping ratio")->check(CLI::Range(0.0, 0.99))->capture_default_str();
  cmd->add_option("--tolerance", o->v_tol, "residual tolerance (band, EI)")
      ->check(CLI::Range(1e-6, 0.99))
      ->capture_default_str();
  cmd->add_option("--type", o->type, "shaper: " + shaper_kind_list() + " (multi: eq. 69-70)")
      ->check(CLI::IsMember(shaper_kind_names()))
      ->capture_default_str();
  cmd->add_flag("--json", o->out.json, "machine-readable output");
  cmd->callback([o, &exit_code] { exit_code = run(*o); });
}

}  // namespace cdpr::cli
