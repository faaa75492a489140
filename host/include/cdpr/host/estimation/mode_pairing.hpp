// Pairing estimated modes with the model's by their shapes (the modal assurance criterion), not by
// the order of their frequencies: two modes that swap order between model and robot still pair right.
#pragma once

#include <complex>
#include <vector>

#include <Eigen/Core>

namespace cdpr::host {

// MAC(a, b) = |aᴴ b|² / (aᴴa · bᴴb), in [0, 1]; 0 when either is zero.
double mac(const Eigen::VectorXcd& a, const Eigen::VectorXcd& b);

// For each model mode (a column of `model`, channels × λ) the index of the estimated mode (a column
// of `estimated`, channels × K) it pairs with, or −1: the assignment that maximises the summed MAC
// among pairs with MAC ≥ min_mac (exhaustive: λ, K ≤ 6).
// The same assignment on any score (λ × K, higher better): the one that maximises the summed score
// among pairs with score ≥ min_score; −1 for a row left unpaired (exhaustive: λ, K ≤ 8).
std::vector<int> pair_by_score(const Eigen::MatrixXd& score, double min_score);

std::vector<int> pair_by_mac(const Eigen::MatrixXcd& model, const Eigen::MatrixXcd& estimated, double min_mac = 0.5,
                             std::vector<double>* macs = nullptr);

}  // namespace cdpr::host
