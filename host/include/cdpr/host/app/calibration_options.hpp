// --calibrate's options, shared by winch-controller and cdpr-sim (the programs add them when the
// calibration is built: it needs Ceres; host/calibration/calibration_run.hpp does the work).
#pragma once

#include <string>
#include <vector>

#include <CLI/CLI.hpp>

namespace cdpr::host {

struct CalibrationOptions {
  bool enabled = false;
  int poses = 12;
  std::string out;
  std::string params = "com,inertia,offsets";
  double step = 0.01, step_time = 0.0, settle = 1.0, record = 10.0, min_tension = 2.0;
  int grid = 9;
  double max_chi2 = 3.0;        // a fit whose reduced chi2 is above this writes no robot
  std::vector<double> x, y, z;  // the region searched (m, MIN MAX each; empty: the workspace's default)
};

inline void add_calibration_options(CLI::App& app, CalibrationOptions& o) {
  auto* g = app.add_option_group("calibration", "the robot calibrates itself through its drives (--calibrate)");
  g->add_flag("--calibrate", o.enabled,
              "visit --poses equilibria chosen for information, excite each by the winches, record every drive's "
              "torque and position, estimate the frequencies, identify the robot (Ceres) and write --out");
  g->add_option("--poses", o.poses, "calibration poses")->check(CLI::Range(1, 200))->capture_default_str();
  g->add_option("--out", o.out, "the identified robot file (--calibrate); its companions are written beside it");
  g->add_option("--calibration-params", o.params, "tiers to identify: com,inertia,gravity,offsets,...")
      ->capture_default_str();
  g->add_option("--excitation-step", o.step, "m: the excitation's step along the controlled position coordinates")
      ->check(CLI::Range(1e-4, 0.2))
      ->capture_default_str();
  g->add_option("--excitation-time", o.step_time, "s: its trapezoid (0: the shortest natural period)")
      ->check(CLI::Range(0.0, 5.0))
      ->capture_default_str();
  g->add_option("--settle", o.settle, "s held before each excitation")
      ->check(CLI::Range(0.0, 60.0))
      ->capture_default_str();
  g->add_option("--record", o.record, "s of free oscillation recorded after each excitation")
      ->check(CLI::Range(2.0, 120.0))
      ->capture_default_str();
  g->add_option("--calibration-grid", o.grid, "candidate poses per axis of the workspace region")
      ->check(CLI::Range(2, 50))
      ->capture_default_str();
  g->add_option("--max-chi2", o.max_chi2,
                "a fit whose reduced chi2 is above this does not explain its records: no robot file is written "
                "(the rows and records are; a large value accepts any fit)")
      ->check(CLI::Range(0.0, 1e12))
      ->capture_default_str();
  // The region as `cdpr workspace --x --y --z` takes it (its default: from the pulleys alone, which for
  // a robot whose home hangs low, as irma4u's at z = -0.119 m, is far above where it works).
  g->add_option("--calibration-x", o.x, "m: the candidate poses' x range (default: the pulleys' span)")
      ->expected(2)
      ->type_name("XMIN XMAX");
  g->add_option("--calibration-y", o.y, "m: their y range (default: the pulleys' span)")
      ->expected(2)
      ->type_name("YMIN YMAX");
  g->add_option("--calibration-z", o.z, "m: their heights' range (default: below the pulleys, as cdpr workspace)")
      ->expected(2)
      ->type_name("ZMIN ZMAX");
}

}  // namespace cdpr::host
