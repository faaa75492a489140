#include "cdpr/kinematics/coordinate_split.hpp"

#include <cmath>

namespace cdpr {

namespace {
const char* const kCoordinateNames[6] = {"x", "y", "z", "e1", "e2", "e3"};
}  // namespace

const char* coordinate_name(int index) {
  return index >= 0 && index < 6 ? kCoordinateNames[index] : "?";
}

int coordinate_index(const char* name) {
  for (int i = 0; i < 6; ++i) {
    const char* a = kCoordinateNames[i];
    const char* b = name;
    while (*a && *a == *b) ++a, ++b;
    if (*a == 0 && *b == 0) return i;
  }
  if (name[0] >= '0' && name[0] <= '5' && name[1] == 0) return name[0] - '0';
  return -1;
}

Status make_split(int n, const int* dependent, CoordinateSplit& split) {
  if (n < kMinCables || n > kMaxCables) return Status::kInvalidArgument;
  bool used[6] = {false, false, false, false, false, false};
  CoordinateSplit s;
  s.n = n;
  for (int k = 0; k < n; ++k) {
    if (dependent[k] < 0 || dependent[k] > 5 || used[dependent[k]]) return Status::kInvalidArgument;
    used[dependent[k]] = true;
    s.order[k] = dependent[k];
  }
  int next = n;
  for (int i = 0; i < 6; ++i) {
    if (!used[i]) s.order[next++] = i;
  }
  split = s;
  return Status::kOk;
}

Status default_controlled_split(int n, CoordinateSplit& split) {
  static constexpr int kTwo[2] = {0, 2};
  static constexpr int kMore[5] = {0, 1, 2, 5, 4};
  return make_split(n, n == 2 ? kTwo : kMore, split);
}

Status choose_split(const MatN6<double>& J, CoordinateSplit& split) {
  const int n = static_cast<int>(J.rows());
  if (n < kMinCables || n > kMaxCables) return Status::kInvalidArgument;
  double norms[6];
  for (int c = 0; c < 6; ++c) norms[c] = J.col(c).norm();
  double best = -1.0;
  CoordinateSplit best_split;
  // Enumerate the n-subsets of {0..5} by bit masks: at most 2^6 = 64 candidates.
  for (int mask = 0; mask < 64; ++mask) {
    int dependent[6];
    int count = 0;
    for (int i = 0; i < 6; ++i) {
      if (mask & (1 << i)) dependent[count++] = i;
    }
    if (count != n) continue;
    MatNN<double> Jd(n, n);
    double scale = 1.0;
    for (int k = 0; k < n; ++k) {
      Jd.col(k) = J.col(dependent[k]);
      scale *= norms[dependent[k]];
    }
    if (!(scale > 0.0)) continue;
    const double measure = std::abs(Eigen::FullPivLU<MatNN<double>>(Jd).determinant()) / scale;
    if (measure > best) {
      best = measure;
      make_split(n, dependent, best_split);
    }
  }
  if (!(best > 1e-10)) return Status::kSingular;
  split = best_split;
  return Status::kOk;
}

}  // namespace cdpr
