// Central finite differences for the derivative checks.
#pragma once

#include <Eigen/Core>

namespace cdpr::test {

// Column k: the fourth-order central difference
//   (−f(x + 2h e_k) + 8 f(x + h e_k) − 8 f(x − h e_k) + f(x − 2h e_k)) / 12h
// of a vector function f of a vector x (truncation O(h⁴), so h ≈ 1e-4..1e-5 sits far above round-off).
template <class F, class X>
Eigen::MatrixXd central_difference(F&& f, const X& x, double h = 1e-5) {
  const Eigen::VectorXd f0 = f(x);
  Eigen::MatrixXd d(f0.size(), x.size());
  for (Eigen::Index k = 0; k < x.size(); ++k) {
    X x1 = x, x2 = x, x3 = x, x4 = x;
    x1[k] += 2 * h;
    x2[k] += h;
    x3[k] -= h;
    x4[k] -= 2 * h;
    d.col(k) = (-f(x1) + 8.0 * f(x2) - 8.0 * f(x3) + f(x4)) / (12.0 * h);
  }
  return d;
}

inline double relative_error(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b) {
  return (a - b).cwiseAbs().maxCoeff() / std::max(1e-12, b.cwiseAbs().maxCoeff());
}

}  // namespace cdpr::test
