// Fixed capacities and the fixed-capacity Eigen types every module uses.
// Sizes are chosen at run time (n = 2..5 cables) inside these compile-time bounds,
// so nothing in the model or the control cycle ever touches the heap.
#pragma once

#include <limits>

#include <Eigen/Core>
#include <Eigen/Geometry>  // cross products

namespace cdpr {

inline constexpr double kPi = 3.14159265358979323846;

inline constexpr int kMinCables = 2;
inline constexpr int kMaxCables = 5;                 // an underactuated 6-DoF robot has at most 5
inline constexpr int kMaxFree = 6 - kMinCables;      // λ = 6 − n ≤ 4 free coordinates
inline constexpr int kMaxUnknowns = 6 + kMaxCables;  // pose + tensions in the equilibrium solve

template <class S>
using Vec3 = Eigen::Matrix<S, 3, 1>;
template <class S>
using Vec6 = Eigen::Matrix<S, 6, 1>;
template <class S>
using Mat3 = Eigen::Matrix<S, 3, 3>;
template <class S>
using Mat6 = Eigen::Matrix<S, 6, 6>;

// n-sized (cables), λ-sized (free coordinates) and mixed fixed-capacity shapes.
template <class S>
using VecN = Eigen::Matrix<S, Eigen::Dynamic, 1, 0, kMaxCables, 1>;
template <class S>
using VecF = Eigen::Matrix<S, Eigen::Dynamic, 1, 0, kMaxFree, 1>;
template <class S>
using MatN6 = Eigen::Matrix<S, Eigen::Dynamic, 6, Eigen::RowMajor, kMaxCables, 6>;
template <class S>
using Mat6F = Eigen::Matrix<S, 6, Eigen::Dynamic, 0, 6, kMaxFree>;
template <class S>
using MatNN = Eigen::Matrix<S, Eigen::Dynamic, Eigen::Dynamic, 0, kMaxCables, kMaxCables>;
template <class S>
using MatNF = Eigen::Matrix<S, Eigen::Dynamic, Eigen::Dynamic, 0, kMaxCables, kMaxFree>;
template <class S>
using MatFF = Eigen::Matrix<S, Eigen::Dynamic, Eigen::Dynamic, 0, kMaxFree, kMaxFree>;
template <class S>
using VecU = Eigen::Matrix<S, Eigen::Dynamic, 1, 0, kMaxUnknowns, 1>;
template <class S>
using MatUU = Eigen::Matrix<S, Eigen::Dynamic, Eigen::Dynamic, 0, kMaxUnknowns, kMaxUnknowns>;

// True for finite numbers; works for double, ceres::Jet and Eigen::AutoDiffScalar alike
// (NaN fails every comparison).
template <class S>
bool is_finite(const S& x) {
  using std::abs;
  return abs(x) <= S(std::numeric_limits<double>::max());
}

template <class Derived>
bool all_finite(const Eigen::MatrixBase<Derived>& m) {
  for (Eigen::Index i = 0; i < m.size(); ++i) {
    if (!is_finite(m.derived().coeff(i))) return false;
  }
  return true;
}

}  // namespace cdpr
