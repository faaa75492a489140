#include "cdpr/host/sim/plant.hpp"

#include <cmath>
#include <limits>

#include <Eigen/Dense>

#include "cdpr/kinematics/swivel_pulley.hpp"
#include "cdpr/model/rotation.hpp"

namespace cdpr::host {

// flatten (GCC, Clang): the swivel-pulley kinematics inlined for each cable, so the outputs the
// plant does not use (w, n, b, ψ's neighbours) are never stored; 14 % of the geometry's instructions.
__attribute__((flatten)) Status Plant::geometry(const State& x, Geometry& g) const {
  const Robot& robot = *robot_;
  g.R = x.q.toRotationMatrix();
  const Vec3<double> p = x.r - g.R * robot.com;  // P = G − R s
  for (int i = 0; i < robot.n; ++i) {
    const Vec3<double> a_prime = g.R * robot.cables[i].attachment;
    const Vec3<double> a = p + a_prime;
    CableGeometry<double> c;
    const Status st = swivel_pulley_kinematics(robot.cables[i], a, a_prime, c);
    if (st != Status::kOk) return st;
    g.t[i] = c.t;
    g.lever[i] = a - x.r;
    g.length[i] = c.length;
  }
  return Status::kOk;
}

void Plant::cable_tensions(const State& x, const Geometry& g, const double* l0, const double* l0_rate,
                           double* tau) const {
  const double m = robot_->mass;
  for (int i = 0; i < robot_->n; ++i) {
    const Vec3<double> v_a = x.v + x.w.cross(g.lever[i]);
    const double rate = g.t[i].dot(v_a) - (l0_rate ? l0_rate[i] : 0.0);  // d(l − l₀)/dt, l̇ by eq. 4-5
    const double k = settings_.ea / l0[i];
    const double c = 2.0 * settings_.cable_damping * std::sqrt(k * m);
    const double pull = k * (g.length[i] - l0[i]) + c * rate;
    tau[i] = pull > 0.0 ? pull : 0.0;  // cables only pull (a NaN pull is none, as fmax made it)
  }
}

void Plant::rates(const State& x, const Geometry& g, const double* tau, Rate& dx) const {
  const Robot& robot = *robot_;
  const double m = robot.mass;
  Vec3<double> F = m * robot.gravity + robot.wrench.force - settings_.linear_damping * x.v;
  Vec3<double> M = robot.wrench.moment - settings_.angular_damping * x.w;
  // G→Q = R(ᴾq′ − ᴾs′); without a force (the usual robot) nothing to add.
  if (!robot.wrench.force.isZero(0.0))
    M += Vec3<double>(g.R * (robot.wrench.point - robot.com)).cross(robot.wrench.force);
  for (int i = 0; i < robot.n; ++i) {
    const Vec3<double> pull = -tau[i] * g.t[i];  // towards the pulley
    F += pull;
    M += g.lever[i].cross(pull);
  }
  dx.r = x.v;
  dx.v = F / m;
  // Euler's equations in the world frame, I = R I_G Rᵀ: ω̇ = R I_G⁻¹ Rᵀ (M − ω × R I_G Rᵀ ω)
  // (the inverse of I_G once, at init, instead of a factorisation per evaluation).
  const Vec3<double> L = g.R * (robot.inertia_com * (g.R.transpose() * x.w));
  dx.w = g.R * (inertia_inverse_ * (g.R.transpose() * Vec3<double>(M - x.w.cross(L))));
  const Eigen::Quaterniond omega(0.0, x.w.x(), x.w.y(), x.w.z());
  dx.q.coeffs() = 0.5 * (omega * x.q).coeffs();  // q̇ = ½ ω ⊗ q (ω in the world frame)
}

Status Plant::forces(const State& x, const double* l0, const double* l0_rate, Rate& dx, double* tensions,
                     double* lengths) const {
  Geometry g;
  const Status st = geometry(x, g);
  if (st != Status::kOk) return st;
  double tau[kMaxCables];
  cable_tensions(x, g, l0, l0_rate, tau);
  rates(x, g, tau, dx);
  for (int i = 0; i < robot_->n; ++i) {
    if (tensions) tensions[i] = tau[i];
    if (lengths) lengths[i] = g.length[i];
  }
  return Status::kOk;
}

Plant::State Plant::displaced(const State& x, const Eigen::Matrix<double, 12, 1>& d) const {
  State y = x;
  y.r += d.segment<3>(0);
  const Vec3<double> theta = d.segment<3>(3);
  const double angle = theta.norm();
  if (angle > 0.0) y.q = Eigen::Quaterniond(Eigen::AngleAxisd(angle, theta / angle)) * x.q;
  y.v += d.segment<3>(6);
  y.w += d.segment<3>(9);
  return y;
}

Vec6<double> Plant::pose_of(const State& x) const {
  return pose_at(x, x.q.toRotationMatrix());
}

Vec6<double> Plant::pose_at(const State& x, const Mat3<double>& R) const {
  Vec6<double> z;
  z.head<3>() = x.r - R * robot_->com;
  z.tail<3>() = angles_from_rotation(robot_->angles, R);
  return z;
}

// The end state's geometry holds R (the same product of the same quaternion): the pose every cycle
// (the workspace statistics) needs no second one.
Vec6<double> Plant::pose() const {
  return at_x_valid_ ? pose_at(x_, at_x_.R) : pose_of(x_);
}

void Plant::set_state(const Vec6<double>& pose, const Vec6<double>& twist) {
  const Mat3<double> R = rotation_matrix(robot_->angles, Vec3<double>(pose.tail<3>()));
  x_.q = Eigen::Quaterniond(R);
  const Vec3<double> s = R * robot_->com;
  x_.r = pose.head<3>() + s;
  x_.w = twist.tail<3>();
  x_.v = twist.head<3>() + x_.w.cross(s);  // v_G = v_P + ω × s′
  at_x_valid_ = false;
}

Vec6<double> Plant::twist() const {
  Vec6<double> t;
  t.head<3>() = x_.v - x_.w.cross(Vec3<double>(x_.q.toRotationMatrix() * robot_->com));
  t.tail<3>() = x_.w;
  return t;
}

double Plant::energy(const double* l0) const {
  const Robot& robot = *robot_;
  const Mat3<double> R = x_.q.toRotationMatrix();
  const Mat3<double> I = R * robot.inertia_com * R.transpose();
  double e = 0.5 * robot.mass * x_.v.squaredNorm() + 0.5 * x_.w.dot(I * x_.w);
  e -= robot.mass * robot.gravity.dot(x_.r);
  const Vec3<double> p = x_.r - R * robot.com;
  e -= robot.wrench.force.dot(Vec3<double>(p + R * robot.wrench.point));
  for (int i = 0; i < robot.n; ++i) {
    const double stretch = lengths_[i] - l0[i];
    if (stretch > 0.0) e += 0.5 * (settings_.ea / l0[i]) * stretch * stretch;
  }
  return e;
}

Eigen::MatrixXd Plant::linearised(const double* l0) const {
  auto f = [&](const State& y) {
    Rate d;
    Eigen::Matrix<double, 12, 1> out;
    forces(y, l0, nullptr, d, nullptr, nullptr);
    out << d.r, y.w, d.v, d.w;  // δθ̇ = ω
    return out;
  };
  Eigen::MatrixXd A(12, 12);
  const double eps = 1e-6;
  for (int j = 0; j < 12; ++j) {
    Eigen::Matrix<double, 12, 1> d = Eigen::Matrix<double, 12, 1>::Zero();
    d[j] = eps;
    A.col(j) = (f(displaced(x_, d)) - f(displaced(x_, -d))) / (2.0 * eps);
  }
  return A;
}

void Plant::bind(const Robot& robot, const PlantSettings& settings) {
  robot_ = &robot;
  settings_ = settings;
  at_x_valid_ = false;
  inertia_inverse_ = robot.inertia_com.inverse();
}

// The rest of the elastic cables: Newton on the net wrench at rest over the 6 pose coordinates
// (r_G, rotation vector), central-difference Jacobian. It starts a little below the guess (the
// rigid equilibrium, where the cables are not yet stretched) so that every cable pulls.
Error Plant::rest(const double* l0, const Vec6<double>& guess, State& x) const {
  const Robot& robot = *robot_;
  const Mat3<double> R0 = rotation_matrix(robot.angles, Vec3<double>(guess.tail<3>()));
  x.q = Eigen::Quaterniond(R0);
  x.r = guess.head<3>() + R0 * robot.com;
  x.v.setZero();
  x.w.setZero();
  double k_sum = 0.0;
  for (int i = 0; i < robot.n; ++i) k_sum += settings_.ea / l0[i];
  x.r += 2.0 * robot.mass * robot.gravity / k_sum;
  auto residual = [&](const State& y, Vec6<double>& r) {
    Rate d;
    const Status st = forces(y, l0, nullptr, d, nullptr, nullptr);
    const Mat3<double> I = y.q.toRotationMatrix() * robot.inertia_com * y.q.toRotationMatrix().transpose();
    r << robot.mass * d.v, I * d.w;  // the net force and moment about G
    return st;
  };
  Vec6<double> r;
  Status st = residual(x, r);
  const double scale = (robot.mass * robot.gravity).norm();
  bool converged = false;
  double previous = std::numeric_limits<double>::infinity();
  for (int it = 0; it < 60 && st == Status::kOk; ++it) {
    // Converged: at the tolerance, or no longer falling at a residual whose position error (r/k) is
    // picometres (with EA ≥ 1e8 N the force's round-off and the difference Jacobian stall it there).
    if (r.norm() < 1e-10 * scale || (r.norm() > 0.9 * previous && r.norm() < 1e-5 * scale)) {
      converged = true;
      break;
    }
    previous = r.norm();
    Eigen::Matrix<double, 6, 6> J;
    for (int j = 0; j < 6; ++j) {
      Eigen::Matrix<double, 12, 1> d = Eigen::Matrix<double, 12, 1>::Zero();
      d[j] = 1e-7;
      Vec6<double> rp, rm;
      residual(displaced(x, d), rp);
      residual(displaced(x, -d), rm);
      J.col(j) = (rp - rm) / 2e-7;
    }
    Eigen::Matrix<double, 12, 1> step = Eigen::Matrix<double, 12, 1>::Zero();
    step.head<6>() = -J.fullPivLu().solve(r);
    // Very stiff cables make the force tolerance finer than positions can resolve: a step at
    // round-off with a small residual is converged too.
    if (step.norm() < 1e-13 && r.norm() < 1e-6 * scale) {
      converged = true;
      break;
    }
    // Backtracking keeps the cables taut and the residual falling.
    double alpha = 1.0;
    State trial = x;
    Vec6<double> rt;
    for (int b = 0; b < 30; ++b, alpha *= 0.5) {
      trial = displaced(x, alpha * step);
      if (residual(trial, rt) == Status::kOk && rt.norm() < r.norm()) break;
    }
    x = trial;
    st = residual(x, r);
  }
  if (st != Status::kOk)
    return make_error(st, std::string("no rest of the elastic cables near the start pose: ") + status_message(st));
  if (!converged)
    return make_error(Status::kNoConvergence,
                      "no rest of the elastic cables near the start pose (Newton did not converge)");
  return Error::ok();
}

// The step from the stiffest mode of the linearised system at the rest.
void Plant::choose_step(const double* l0, double control_period) {
  const Eigen::EigenSolver<Eigen::MatrixXd> eig(linearised(l0), false);
  omega_max_ = 0.0;
  for (int k = 0; k < 12; ++k) omega_max_ = std::fmax(omega_max_, std::abs(eig.eigenvalues()[k]));
  const double h_max = settings_.step_phase / omega_max_;
  substeps_ = static_cast<int>(std::ceil(control_period / h_max - 1e-9));
  if (substeps_ < 1) substeps_ = 1;
  h_ = control_period / substeps_;
}

Error Plant::init(const Robot& robot, const PlantSettings& settings, double control_period,
                  const VecN<double>& unstretched, const Vec6<double>& guess) {
  if (Error e = check_plant_settings(settings)) return e;
  if (!(control_period > 0.0) || unstretched.size() != robot.n || !unstretched.allFinite())
    return make_error(Status::kInvalidArgument, "a control period > 0 and one unstretched length per cable are needed");
  for (int i = 0; i < robot.n; ++i)
    if (!(unstretched[i] > 0.0))
      return make_error(Status::kInvalidArgument,
                        std::string("cable ") + robot.cables[i].name + ": the unstretched length must be positive");
  bind(robot, settings);
  const double* l0 = unstretched.data();
  State x;
  if (Error e = rest(l0, guess, x)) return e;
  x_ = x;
  tensions_.resize(robot.n);
  lengths_.resize(robot.n);
  Rate d;
  forces(x_, l0, nullptr, d, tensions_.data(), lengths_.data());
  for (int i = 0; i < robot.n; ++i) {
    if (!(tensions_[i] > 0.0))
      return make_error(Status::kSlackCable, std::string("cable ") + robot.cables[i].name + " is slack at the start");
    slack_[i] = false;
  }
  choose_step(l0, control_period);
  time_ = 0.0;
  slack_count_ = 0;
  return Error::ok();
}

// flatten: the four stages' geometry, tensions and rates inlined into the step (9 % of its
// instructions; the simulation's results are bit-identical).
__attribute__((flatten)) Status Plant::integrate(const double* from, const double* to, double h) {
  auto add = [](const State& x, const Rate& d, double dt) {
    State y = x;
    y.r += dt * d.r;
    y.v += dt * d.v;
    y.w += dt * d.w;
    y.q.coeffs() += dt * d.q.coeffs();
    return y;
  };
  const int n = robot_->n;
  double mid[kMaxCables], rate[kMaxCables];
  for (int i = 0; i < n; ++i) {
    mid[i] = 0.5 * (from[i] + to[i]);
    rate[i] = h > 0.0 ? (to[i] - from[i]) / h : 0.0;
  }
  // Four stages; the first at x_ reuses the geometry the last step ended with (the state has not
  // moved since), the end state's geometry gives the outputs and the next step's first stage.
  Rate k1, k2, k3, k4;
  double tau[kMaxCables];
  Status st = at_x_valid_ ? Status::kOk : geometry(x_, at_x_);
  if (st != Status::kOk) return st;
  cable_tensions(x_, at_x_, from, rate, tau);
  rates(x_, at_x_, tau, k1);
  st = forces(add(x_, k1, 0.5 * h), mid, rate, k2, nullptr, nullptr);
  if (st == Status::kOk) st = forces(add(x_, k2, 0.5 * h), mid, rate, k3, nullptr, nullptr);
  if (st == Status::kOk) st = forces(add(x_, k3, h), to, rate, k4, nullptr, nullptr);
  if (st != Status::kOk) return st;
  x_.r += (h / 6.0) * (k1.r + 2.0 * k2.r + 2.0 * k3.r + k4.r);
  x_.v += (h / 6.0) * (k1.v + 2.0 * k2.v + 2.0 * k3.v + k4.v);
  x_.w += (h / 6.0) * (k1.w + 2.0 * k2.w + 2.0 * k3.w + k4.w);
  x_.q.coeffs() += (h / 6.0) * (k1.q.coeffs() + 2.0 * k2.q.coeffs() + 2.0 * k3.q.coeffs() + k4.q.coeffs());
  x_.q.normalize();
  time_ += h;
  at_x_valid_ = false;
  st = geometry(x_, at_x_);
  if (st != Status::kOk) return st;
  at_x_valid_ = true;
  cable_tensions(x_, at_x_, to, rate, tensions_.data());
  for (int i = 0; i < robot_->n; ++i) lengths_[i] = at_x_.length[i];
  for (int i = 0; i < robot_->n; ++i) {
    const bool now_slack = !(tensions_[i] > 0.0);
    if (now_slack && !slack_[i]) {
      if (slack_count_ < kMaxSlackEvents) events_[slack_count_] = SlackEvent{i, time_};
      ++slack_count_;
    }
    slack_[i] = now_slack;
  }
  return Status::kOk;
}

}  // namespace cdpr::host
