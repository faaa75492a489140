// An oscillation record as a motion-capture system exports it: a header row, then one row per
// sample, the first column time in seconds, the others channels (marker coordinates or pose
// coordinates, any units). Host code: the estimators read it, the simulated experiments write it.
#pragma once

#include <string>
#include <vector>

#include <Eigen/Core>

#include "cdpr/host/error.hpp"

namespace cdpr::host {

struct OscillationRecord {
  std::vector<std::string> names;  // the channels' names (the header without the time column)
  std::vector<double> t;           // s, one per sample
  Eigen::MatrixXd y;               // samples × channels

  int samples() const { return static_cast<int>(t.size()); }
  int channels() const { return static_cast<int>(y.cols()); }
  // The mean sampling interval (s); 0 for fewer than two samples.
  double sample_period() const {
    return t.size() < 2 ? 0.0 : (t.back() - t.front()) / static_cast<double>(t.size() - 1);
  }
};

// The fewest samples an estimator accepts.
constexpr int kMinRecordSamples = 64;

// Parses CSV text (commas, optional spaces, '#' comment lines skipped). Fails (kInvalidArgument)
// naming the line for ragged rows and cells that are not numbers; read and write name the path.
Result<OscillationRecord> parse_record_csv(const std::string& text);
Result<OscillationRecord> read_record_csv(const std::string& path);
Error write_record_csv(const std::string& path, const OscillationRecord& record);

// What is wrong with a record for frequency estimation (kInvalidArgument), or ok: too few samples,
// NaN or Inf (row and channel), a time column that does not increase or is unevenly sampled (row),
// a constant channel (its name). Rows are numbered as data rows from 1 (the header is line 1).
Error check_record(const OscillationRecord& record);

}  // namespace cdpr::host
