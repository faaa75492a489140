// Identification data: experiments in the format of ../shared/data/unibo-experiments/experiments.json.
// `rows`, each with `cables` (the names, or numbers, of the robot file's cables attached in that
// experiment), `l` (measured cable lengths in that order, m), `f_exp` (measured natural frequencies,
// Hz; 0 = not identified) and optionally `f_model` (a reference model's frequencies in the same order:
// which model mode a 0 stands for), a measured `pose` (with `pose_measured: true`; the unibo file's
// `pose` is the authors' computed equilibrium, not a measurement) and measured `tensions` (N). Other
// keys (`exp`, `n_cables`, `flag`) are kept or ignored.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "cdpr/capacity.hpp"
#include "cdpr/host/error.hpp"
#include "cdpr/model/robot.hpp"

namespace cdpr::host {

struct ExperimentRow {
  int row = 0;  // 1-based position in the file
  int exp = 0;  // the file's `exp` number (= row when absent)
  int n_cables = 0;
  int cables[kMaxCables] = {};  // indices into the robot file's cables
  VecN<double> lengths;         // measured, in the order of `cables`
  // Measured frequencies ascending, each with the rank of the model mode it belongs to (from
  // `f_model`'s order; by ascending order of the measured ones when `f_model` is absent).
  std::vector<double> f_exp;
  std::vector<int> mode;  // 0-based rank among the model's ascending frequencies
  bool has_pose = false;
  Vec6<double> pose = Vec6<double>::Zero();  // the file's `pose` (a guess; a measurement if has_pose)
  bool has_guess = false;
  bool has_tensions = false;
  VecN<double> tensions;
};

// Parses and checks the rows against the robot. Fails (kInvalidArgument) with a message naming the
// row (and `exp`): a file that is not JSON (with the byte position), rows with the wrong number of
// lengths, cables the robot lacks, values that are not finite numbers, rows without any identified
// frequency. read_experiments() prefixes the path.
// Every number error (1e999, out-of-range integers, a cable id 4294967297, a wrong type) is refused
// naming the row, never an abort.
Result<std::vector<ExperimentRow>> parse_experiments(const std::string& text, const Robot& robot);
// Input caps (stated in `cdpr ident --help`): a larger file is refused before it is read.
inline constexpr std::uint64_t kMaxExperimentsBytes = 8u << 20;  // 8 MiB (the paper's 98 rows: 51 kB)
inline constexpr std::size_t kMaxExperimentRows = 10000;
Result<std::vector<ExperimentRow>> read_experiments(const std::string& path, const Robot& robot);

}  // namespace cdpr::host
