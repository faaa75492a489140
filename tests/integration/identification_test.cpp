// Identification (Ceres) through the model's own templated equations: the Jacobian of every row's
// frequencies (Jets, the implicit-function theorem, the eigenvalue sensitivity) against finite
// differences of the whole double pipeline; recovery of a known perturbed robot within the reported
// σ (χ²); unobservable parameter sets named; bad experiment files refused naming the row; the real
// experiments (../shared/data, skipped when absent): identification on training folds lowers the
// held-out error below the calibrated robot's.
#include <cmath>
#include <cstdio>
#include <fstream>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <Eigen/Dense>

#include "cdpr/kinematics/coordinate_split.hpp"
#include "cdpr/host/config/robot_file.hpp"
#include "cdpr/host/estimation/oscillation_campaign.hpp"
#include "cdpr/host/identification/cross_validation.hpp"
#include "cdpr/host/identification/identification.hpp"
#include "cdpr/host/identification/row_model.hpp"
#include "calibrated_robot.hpp"
#include "synthetic_experiments.hpp"
#include "test_support.hpp"

namespace cdpr::host {
namespace {

using json = nlohmann::json;

// The rows of an experiments text, or false with the error's message in `error`.
bool parse_rows(const std::string& text, const Robot& robot, std::vector<ExperimentRow>& rows, std::string& error) {
  Result<std::vector<ExperimentRow>> parsed = parse_experiments(text, robot);
  if (!parsed) {
    error = parsed.error().message;
    return false;
  }
  rows = std::move(parsed).value();
  return true;
}

#define ASSERT_OK(call)                                             \
  do {                                                              \
    const Error assert_ok_error = (call);                           \
    ASSERT_TRUE(assert_ok_error.is_ok()) << assert_ok_error.what(); \
  } while (0)

using test::kSubsets;
using test::synthetic_experiments;

Robot perturbed(const Robot& r) {
  Robot t = r;
  t.com += Vec3<double>(0.006, -0.004, 0.012);
  t.inertia_com(0, 0) *= 1.08;
  t.inertia_com(2, 2) *= 0.95;
  t.inertia_com(0, 1) += 0.004;
  t.inertia_com(1, 0) += 0.004;
  const double tilt = 0.5 * kPi / 180.0;
  t.gravity = t.gravity.norm() * Vec3<double>(std::sin(tilt), 0.0, -std::cos(tilt));
  return t;
}

TEST(Identification, JacobianMatchesFiniteDifferencesOfTheWholePipeline) {
  const Robot robot = test::load_robot("unibo-4cable");
  std::vector<ExperimentRow> rows;
  std::string error;
  ASSERT_TRUE(parse_rows(synthetic_experiments(robot, 2, 0.0, 3), robot, rows, error)) << error;
  const ParameterLayout L = make_layout(robot, {Tier::kCom, Tier::kInertia, Tier::kGravity, Tier::kMass, Tier::kOffsets,
                                                Tier::kAttachments, Tier::kPulleys, Tier::kRadii});
  const std::vector<double> p0 = initial_parameters(robot, L);
  double worst = 0.0;
  for (const ExperimentRow& row : rows) {
    RowModel m;
    ASSERT_EQ(solve_row(robot, L, p0.data(), row, row_initial_guess(robot, row), m), Status::kOk);
    ASSERT_EQ(row_jacobian(robot, L, p0.data(), row, m), Status::kOk);
    const Vec6<double> at = m.analysis.pose;
    for (int k = 0; k < L.total; ++k) {
      const double h = 1e-6 * std::max(1.0, std::fabs(p0[k]));
      std::vector<double> hi = p0, lo = p0;
      hi[k] += h;
      lo[k] -= h;
      RowModel mh, ml;
      ASSERT_EQ(solve_row(robot, L, hi.data(), row, at, mh), Status::kOk);
      ASSERT_EQ(solve_row(robot, L, lo.data(), row, at, ml), Status::kOk);
      for (int j = 0; j < m.f.size(); ++j) {
        const double fd = (mh.f[j] - ml.f[j]) / (2 * h);
        const double scale = m.df.row(j).cwiseAbs().maxCoeff();
        worst = std::max(worst, std::fabs(fd - m.df(j, k)) / scale);
      }
    }
  }
  std::printf("identification Jacobian: %d parameters, %zu rows, worst |analytic - FD| / row scale %.2e\n", L.total,
              rows.size(), worst);
  EXPECT_LT(worst, 1e-6);
}

TEST(Identification, RecoversAPerturbedRobotWithinItsSigma) {
  const Robot nominal = test::load_robot("unibo-4cable");
  const Robot truth = perturbed(nominal);
  double chi2_sum = 0.0;
  const int seeds = 12, dof = 9;
  for (int seed = 1; seed <= seeds; ++seed) {
    std::vector<ExperimentRow> rows;
    std::string error;
    ASSERT_TRUE(parse_rows(synthetic_experiments(truth, 12, 0.005, 100 + seed), nominal, rows, error)) << error;
    IdentSettings s;
    s.tiers = {Tier::kCom, Tier::kInertia, Tier::kGravity};
    s.sigma_f = 0.005;
    s.prior_scale = 100.0;  // nearly free: the recovery is the data's
    IdentResult r;
    ASSERT_OK(identify(nominal, rows, s, r));
    const std::vector<double> t = initial_parameters(truth, r.layout);
    // χ² of com and inertia (9 parameters) with the reported covariance.
    Eigen::MatrixXd cov(dof, dof);
    Eigen::VectorXd d(dof);
    for (int i = 0; i < dof; ++i) {
      d[i] = r.flat[i] - t[i];
      for (int k = 0; k < dof; ++k) cov(i, k) = r.correlation(i, k) * r.parameters[i].sigma * r.parameters[k].sigma;
    }
    const double chi2 = d.dot(cov.ldlt().solve(d));
    chi2_sum += chi2;
    const Vec3<double> g = r.robot.gravity.normalized(), gt = truth.gravity.normalized();
    std::printf(
        "seed %d: %d rows, %s in %d iterations, chi2 %.2f (%d dof), reduced data chi2 %.2f; com %.4f %.4f %.4f "
        "(truth %.4f %.4f %.4f); gravity off by %.3f deg\n",
        seed, static_cast<int>(rows.size()), r.termination.c_str(), r.iterations, chi2, dof, r.chi2_reduced,
        r.robot.com.x(), r.robot.com.y(), r.robot.com.z(), truth.com.x(), truth.com.y(), truth.com.z(),
        std::acos(std::min(1.0, g.dot(gt))) * 180 / kPi);
    EXPECT_LT(chi2, 33.7) << "seed " << seed;  // the 99.99 % point of χ²(9)
  }
  const double mean = chi2_sum / seeds;
  std::printf("mean chi2 %.2f over %d seeds (expected %d)\n", mean, seeds, dof);
  EXPECT_GT(mean, 0.25 * dof);
  EXPECT_LT(mean, 2.5 * dof);
}

TEST(Identification, UnobservableSetsAreNamed) {
  const Robot robot = test::load_robot("unibo-4cable");
  std::vector<ExperimentRow> rows;
  std::string error;
  ASSERT_TRUE(parse_rows(synthetic_experiments(robot, 4, 0.0, 9), robot, rows, error)) << error;
  {  // mass with frequencies and lengths only: it scales with the inertia
    IdentSettings s;
    s.tiers = {Tier::kMass, Tier::kInertia};
    IdentResult r;
    (void)identify(robot, rows, s, r);
    ASSERT_FALSE(r.unobservable.empty()) << "weakest: " << r.weakest_direction;
    std::printf("mass + inertia: %s\n", r.unobservable[0].c_str());
    EXPECT_NE(r.unobservable[0].find("mass"), std::string::npos) << r.unobservable[0];
  }
  {  // pulley points and gravity: nothing fixes the frame (moving every pulley together changes nothing)
    IdentSettings s;
    s.tiers = {Tier::kPulleys, Tier::kGravity};
    IdentResult r;
    (void)identify(robot, rows, s, r);
    std::printf("pulleys + gravity: %zu unobservable directions; weakest %s\n", r.unobservable.size(),
                r.weakest_direction.c_str());
    EXPECT_GE(r.unobservable.size(), 3u);
    EXPECT_NE(r.weakest_direction.find("pulley"), std::string::npos);
  }
}

TEST(Identification, BadExperimentFilesAreRefusedNamingTheRow) {
  const Robot robot = test::load_robot("unibo-4cable");
  std::vector<ExperimentRow> rows;
  std::string error;
  const std::string good = R"({"cables": [1, 2, 3], "l": [1.2, 1.3, 1.4], "f_exp": [1.1, 1.5, 2.0]})";
  struct Case {
    std::string bad, expect;
  };
  const std::vector<Case> cases = {
      {R"({"exp": 7, "cables": [1, 2, 3], "l": [1.2, 1.3], "f_exp": [1.1, 1.5, 2.0]})",
       "row 2 (exp 7): 2 lengths for 3 cables"},
      {R"({"cables": [1, 2, 9], "l": [1.2, 1.3, 1.4], "f_exp": [1.1]})",
       "row 2 (exp 2): cable '9' is not in the robot"},
      {R"({"cables": [1, 2, 3], "l": [1.2, "nan", 1.4], "f_exp": [1.1]})",
       "row 2 (exp 2): \"l\" must be an array of finite"},
      {R"({"cables": [1, 2, 3], "l": [1.2, 1.3, 1.4], "f_exp": [null, 1.0, 2.0]})", "row 2 (exp 2): \"f_exp\""},
      {R"({"cables": [1, 2, 3], "l": [1.2, 1.3, 1.4], "f_exp": [0, 0, 0]})", "row 2 (exp 2): no identified frequency"},
  };
  for (const Case& c : cases) {
    EXPECT_FALSE(parse_rows("{\"rows\": [" + good + ", " + c.bad + "]}", robot, rows, error));
    EXPECT_NE(error.find(c.expect), std::string::npos) << error;
  }
  EXPECT_FALSE(parse_rows("{\"rows\": [" + good + ",]", robot, rows, error));
  EXPECT_NE(error.find("not JSON"), std::string::npos) << error;
  EXPECT_TRUE(parse_rows("{\"rows\": [" + good + "]}", robot, rows, error)) << error;
}

// The authors' 98 experiments, with their calibrated robot: identified on training folds, the
// held-out error falls below the calibrated robot's on the same rows.
TEST(Identification, OnTheRealExperimentsHeldOutErrorFallsBelowTheCalibratedRobots) {
  const std::string dir = std::string(CDPR_SHARED_DIR) + "/data/unibo-experiments/";
  std::ifstream cf(dir + "robot-calibrated.json"), ef(dir + "experiments.json");
  if (!cf || !ef) GTEST_SKIP() << "no ../shared/data/unibo-experiments here";
  const json cal = json::parse(cf);
  std::stringstream es;
  es << ef.rdbuf();
  const Robot robot = test::calibrated_robot(cal);
  std::vector<ExperimentRow> rows;
  std::string error;
  ASSERT_TRUE(parse_rows(es.str(), robot, rows, error)) << error;
  IdentSettings s;
  CrossValidation cv;
  Result<CrossValidation> validated = cross_validate(robot, rows, s, 5, 1);
  ASSERT_TRUE(validated) << validated.error().message;
  cv = *validated;
  for (const std::string& n : cv.notes) std::printf("  %s\n", n.c_str());
  for (const ArchitectureError& a : cv.architectures)
    std::printf(
        "real data, %d cables (%d frequencies), 5-fold held-out |df|/f: calibrated mean %.2f %% max %.2f %%; "
        "identified mean %.2f %% max %.2f %%\n",
        a.cables, a.measured, a.mean_initial, a.max_initial, a.mean_identified, a.max_identified);
  std::printf("real data, all: calibrated %.2f %%, identified %.2f %% (held out)\n", cv.mean_initial,
              cv.mean_identified);
  EXPECT_LT(cv.mean_identified, cv.mean_initial);
}

// End to end: free oscillations of a robot whose centre of mass is 1-1.5 cm off the file's, on the plant
// (stiff cables, 0.1 mm marker noise), estimated by the pencil, paired by MAC: identification from the
// nominal file recovers the centre of mass within its σ (24 experiments, ~20 s).
TEST(Identification, FromPlantExperimentsThroughTheEstimatorRecoversTheCentreOfMass) {
  const Robot nominal = test::load_robot("unibo-4cable");
  Robot truth = nominal;
  truth.com += Vec3<double>(0.010, -0.005, 0.015);
  json rows = json::array();
  for (const auto& ids : kSubsets) {
    Robot sub;
    ASSERT_EQ(select_cables(truth, ids.data(), static_cast<int>(ids.size()), sub), Status::kOk);
    CampaignSettings cs;
    cs.equilibria = 8;
    cs.seed = 21;
    cs.close_pair_hz = 0.0;
    cs.min_tension = 8.0;
    cs.experiment.plant.ea = 1e8;
    Result<CampaignResult> ran = run_campaign(sub, cs);
    ASSERT_TRUE(ran) << ran.error().message;
    const CampaignResult& cr = *ran;
    for (const CampaignCase& c : cr.cases) {
      json names = json::array(), l = json::array(), f = json::array();
      for (int id : ids) names.push_back(nominal.cables[id].name);
      for (int i = 0; i < sub.n; ++i) l.push_back(c.lengths[i]);
      for (int j = 0; j < c.experiment.model.modal.lambda; ++j) {
        const double e = relative_error_pct(c, j, true);
        f.push_back(std::isfinite(e) ? c.experiment.model.modal.frequencies_hz[j] * (1 + e / 100) : 0.0);
      }
      rows.push_back({{"cables", names}, {"l", l}, {"f_exp", f}});
    }
  }
  std::vector<ExperimentRow> parsed;
  std::string error;
  ASSERT_TRUE(parse_rows(json{{"rows", rows}}.dump(), nominal, parsed, error)) << error;
  IdentSettings s;
  s.tiers = {Tier::kCom};
  s.sigma_f = 1e-3;
  s.prior_scale = 100.0;
  IdentResult r;
  ASSERT_OK(identify(nominal, parsed, s, r));
  for (int a = 0; a < 3; ++a) {
    std::printf("plant + pencil + ident: com[%d] %.5f +- %.5f m (truth %.5f, file %.5f)\n", a, r.flat[a],
                r.parameters[a].sigma, truth.com[a], nominal.com[a]);
    EXPECT_LT(std::fabs(r.flat[a] - truth.com[a]), std::max(4.0 * r.parameters[a].sigma, 5e-4)) << a;
  }
  // x and y are weakly observable (σ 2-3 mm); z, which the frequencies see most, within 2 mm; overall
  // closer to the truth than the file is.
  EXPECT_LT(std::fabs(r.flat[2] - truth.com[2]), 2e-3);
  EXPECT_LT((Vec3<double>(r.flat[0], r.flat[1], r.flat[2]) - truth.com).norm(), 0.5 * (nominal.com - truth.com).norm());
}

// --huber: two rows with a mispicked frequency (+15 %) pull the plain fit off; the Huber loss keeps the
// centre of mass near the truth. --sigma-rel: noise proportional to f (0.5 %) weighted as such gives a
// reduced χ² near 1.
TEST(Identification, RobustLossAndRelativeSigmaAct) {
  const Robot nominal = test::load_robot("unibo-4cable");
  Robot truth = nominal;
  truth.com += Vec3<double>(0.0, 0.0, 0.012);
  json doc = json::parse(synthetic_experiments(truth, 10, 0.002, 77));
  doc["rows"][0]["f_exp"][0] = doc["rows"][0]["f_exp"][0].get<double>() * 1.15;
  doc["rows"][11]["f_exp"][1] = doc["rows"][11]["f_exp"][1].get<double>() * 1.15;
  std::vector<ExperimentRow> rows;
  std::string error;
  ASSERT_TRUE(parse_rows(doc.dump(), nominal, rows, error)) << error;
  IdentSettings s;
  s.tiers = {Tier::kCom};
  s.sigma_f = 0.002;
  s.prior_scale = 100.0;
  IdentResult plain, robust;
  ASSERT_OK(identify(nominal, rows, s, plain));
  s.huber = 2.0;
  ASSERT_OK(identify(nominal, rows, s, robust));
  const double e_plain = std::fabs(plain.flat[2] - truth.com.z()), e_robust = std::fabs(robust.flat[2] - truth.com.z());
  std::printf("com z with two outliers: plain %.5f m (off %.2e), Huber %.5f m (off %.2e), truth %.5f\n", plain.flat[2],
              e_plain, robust.flat[2], e_robust, truth.com.z());
  EXPECT_LT(e_robust, 0.5 * e_plain);
  // Relative noise, relative weights.
  std::mt19937 rng(5);
  std::normal_distribution<double> g(0.0, 0.005);
  json rel = json::parse(synthetic_experiments(truth, 10, 0.0, 78));
  for (auto& row : rel["rows"])
    for (auto& f : row["f_exp"]) f = f.get<double>() * (1.0 + g(rng));
  ASSERT_TRUE(parse_rows(rel.dump(), nominal, rows, error)) << error;
  IdentSettings r;
  r.tiers = {Tier::kCom};
  r.sigma_rel = 0.005;
  r.prior_scale = 100.0;
  IdentResult fit;
  ASSERT_OK(identify(nominal, rows, r, fit));
  std::printf("relative noise 0.5 %%, --sigma-rel 0.005: reduced chi2 %.2f\n", fit.chi2_reduced);
  EXPECT_GT(fit.chi2_reduced, 0.5);
  EXPECT_LT(fit.chi2_reduced, 1.6);
}

}  // namespace
}  // namespace cdpr::host
