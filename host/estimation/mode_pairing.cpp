#include "cdpr/host/estimation/mode_pairing.hpp"

#include <cmath>

namespace cdpr::host {
namespace {

struct Search {
  const Eigen::MatrixXd* m;
  double min_mac;
  std::vector<int> current, best;
  std::vector<bool> used;
  double best_sum = -1.0;
  void run(int i, double sum) {
    if (i == static_cast<int>(current.size())) {
      if (sum > best_sum) {
        best_sum = sum;
        best = current;
      }
      return;
    }
    current[i] = -1;
    run(i + 1, sum);
    for (int k = 0; k < m->cols(); ++k)
      if (!used[k] && (*m)(i, k) >= min_mac) {
        used[k] = true;
        current[i] = k;
        run(i + 1, sum + (*m)(i, k));
        used[k] = false;
        current[i] = -1;
      }
  }
};

}  // namespace

double mac(const Eigen::VectorXcd& a, const Eigen::VectorXcd& b) {
  const double na = a.squaredNorm(), nb = b.squaredNorm();
  if (!(na > 0.0) || !(nb > 0.0)) return 0.0;
  return std::norm(a.dot(b)) / (na * nb);
}

std::vector<int> pair_by_score(const Eigen::MatrixXd& score, double min_score) {
  const int lambda = static_cast<int>(score.rows()), k = static_cast<int>(score.cols());
  Search s{&score, min_score, std::vector<int>(lambda, -1), std::vector<int>(lambda, -1), std::vector<bool>(k, false)};
  if (lambda <= 8 && k <= 8) s.run(0, 0.0);
  return s.best;
}

std::vector<int> pair_by_mac(const Eigen::MatrixXcd& model, const Eigen::MatrixXcd& estimated, double min_mac,
                             std::vector<double>* macs) {
  const int lambda = static_cast<int>(model.cols()), k = static_cast<int>(estimated.cols());
  Eigen::MatrixXd m(lambda, k);
  for (int i = 0; i < lambda; ++i)
    for (int j = 0; j < k; ++j) m(i, j) = mac(model.col(i), estimated.col(j));
  const std::vector<int> best = pair_by_score(m, min_mac);
  if (macs) {
    macs->assign(lambda, 0.0);
    for (int i = 0; i < lambda; ++i)
      if (best[i] >= 0) (*macs)[i] = m(i, best[i]);
  }
  return best;
}

}  // namespace cdpr::host
