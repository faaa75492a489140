#include "cdpr/host/estimation/marker_repair.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>

#include <fmt/format.h>

namespace cdpr::host {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

Eigen::Vector3d at(const Eigen::MatrixXd& xyz, int k, int m) {
  return xyz.block<1, 3>(k, 3 * m).transpose();
}

bool seen(const Eigen::MatrixXd& xyz, int k, int m) {
  return at(xyz, k, m).allFinite();
}

// One-frame label swaps: at frame k, markers a and b each nearer the other's position interpolated
// from k − 1 and k + 1 (squared distances 16× smaller, i.e. 4× in distance).
int undo_swaps(Eigen::MatrixXd& xyz, int markers, std::vector<MarkerRepairReport::Marker>& report) {
  int events = 0;
  const int n = static_cast<int>(xyz.rows());
  for (int k = 1; k + 1 < n; ++k)
    for (int a = 0; a < markers; ++a)
      for (int b = a + 1; b < markers; ++b) {
        if (!seen(xyz, k - 1, a) || !seen(xyz, k, a) || !seen(xyz, k + 1, a) || !seen(xyz, k - 1, b) ||
            !seen(xyz, k, b) || !seen(xyz, k + 1, b))
          continue;
        const Eigen::Vector3d pa = 0.5 * (at(xyz, k - 1, a) + at(xyz, k + 1, a));
        const Eigen::Vector3d pb = 0.5 * (at(xyz, k - 1, b) + at(xyz, k + 1, b));
        const Eigen::Vector3d xa = at(xyz, k, a), xb = at(xyz, k, b);
        const double kept = (xa - pa).squaredNorm() + (xb - pb).squaredNorm();
        const double swapped = (xa - pb).squaredNorm() + (xb - pa).squaredNorm();
        if (!(16.0 * swapped < kept)) continue;
        xyz.block<1, 3>(k, 3 * a) = xb.transpose();
        xyz.block<1, 3>(k, 3 * b) = xa.transpose();
        ++report[a].swaps;
        ++report[b].swaps;
        ++events;
      }
  return events;
}

// The cubic (or line) through the seen frames around the gap [s, e] at time t.
double bridge(const std::vector<double>& t, const Eigen::MatrixXd& xyz, int c, const std::vector<int>& knots,
              double at_t) {
  double v = 0.0;
  for (std::size_t i = 0; i < knots.size(); ++i) {
    double w = 1.0;
    for (std::size_t j = 0; j < knots.size(); ++j)
      if (j != i) w *= (at_t - t[knots[j]]) / (t[knots[i]] - t[knots[j]]);
    v += w * xyz(knots[i], c);
  }
  return v;
}

// Fills marker m's interior gaps of at most `max_frames` frames; counts every gap.
void fill_gaps(const std::vector<double>& t, Eigen::MatrixXd& xyz, int m, int max_frames,
               MarkerRepairReport::Marker& r) {
  const int n = static_cast<int>(xyz.rows());
  for (int s = 0; s < n;) {
    if (seen(xyz, s, m)) {
      ++s;
      continue;
    }
    int e = s;
    while (e + 1 < n && !seen(xyz, e + 1, m)) ++e;
    const int length = e - s + 1;
    r.unseen += length;
    r.longest_gap = std::max(r.longest_gap, length);
    if (s > 0 && e + 1 < n && length <= max_frames) {
      std::vector<int> knots;
      if (s >= 2 && seen(xyz, s - 2, m)) knots.push_back(s - 2);
      knots.push_back(s - 1);
      knots.push_back(e + 1);
      if (e + 2 < n && seen(xyz, e + 2, m)) knots.push_back(e + 2);
      if (knots.size() == 3) knots = {s - 1, e + 1};  // symmetric or straight, never lopsided
      for (int k = s; k <= e; ++k)
        for (int a = 0; a < 3; ++a) xyz(k, 3 * m + a) = bridge(t, xyz, 3 * m + a, knots, t[k]);
      ++r.gaps_filled;
      r.frames_filled += length;
    }
    s = e + 1;
  }
}

// The longest run of frames in which every kept marker is seen: [first, first + length).
void longest_run(const Eigen::MatrixXd& xyz, const std::vector<bool>& keep, int& first, int& length) {
  first = 0;
  length = 0;
  const int n = static_cast<int>(xyz.rows());
  for (int k = 0, start = 0; k <= n; ++k) {
    bool all = k < n;
    for (std::size_t m = 0; all && m < keep.size(); ++m) all = !keep[m] || seen(xyz, k, static_cast<int>(m));
    if (all) continue;
    if (k - start > length) {
      first = start;
      length = k - start;
    }
    start = k + 1;
  }
}

}  // namespace

Result<RepairedRecord> repair_markers(const MarkerTrack& track, const MarkerRepairOptions& o) {
  const int markers = static_cast<int>(track.markers.size());
  const int n = track.frames();
  if (!(o.max_gap >= 0.0) || !std::isfinite(o.max_gap))
    return make_error(Status::kInvalidArgument, "the longest gap to fill must be >= 0 s");
  if (markers == 0 || n < 2 || track.xyz.rows() != n || track.xyz.cols() != 3 * markers || !(track.rate > 0.0))
    return make_error(Status::kInvalidArgument, "the marker track is empty or inconsistent");
  RepairedRecord out;
  MarkerRepairReport& rep = out.report;
  rep.max_gap_frames = static_cast<int>(std::floor(o.max_gap * track.rate + 1e-9));
  for (const std::string& name : track.markers) {
    MarkerRepairReport::Marker m;
    m.name = name;
    rep.markers.push_back(m);
  }
  Eigen::MatrixXd xyz = track.xyz;
  if (o.fix_swaps) rep.swaps = undo_swaps(xyz, markers, rep.markers);
  for (int m = 0; m < markers; ++m) fill_gaps(track.t, xyz, m, rep.max_gap_frames, rep.markers[m]);
  // Drop markers while leaving one out lengthens the usable run by more than 10 %.
  std::vector<bool> keep(markers, true);
  int first = 0, length = 0;
  longest_run(xyz, keep, first, length);
  for (int kept = markers; kept > 1; --kept) {
    int best = -1, best_first = first, best_length = length;
    for (int m = 0; m < markers; ++m) {
      if (!keep[m]) continue;
      keep[m] = false;
      int f = 0, l = 0;
      longest_run(xyz, keep, f, l);
      keep[m] = true;
      if (l > best_length) best = m, best_first = f, best_length = l;
    }
    if (best < 0 || best_length <= 1.1 * length) break;
    keep[best] = false;
    rep.markers[best].dropped = true;
    rep.markers[best].why = fmt::format("unseen for {} frames, the longest gap {} frames (> {} filled)",
                                        rep.markers[best].unseen, rep.markers[best].longest_gap, rep.max_gap_frames);
    first = best_first;
    length = best_length;
  }
  if (length < kMinRecordSamples)
    return make_error(Status::kInvalidArgument,
                      fmt::format("no run of {} frames with the markers seen throughout (the longest: {} frames); "
                                  "gaps longer than {:.3g} s are not filled",
                                  kMinRecordSamples, length, o.max_gap));
  rep.first_frame = first;
  rep.last_frame = first + length - 1;
  OscillationRecord& r = out.record;
  for (int m = 0; m < markers; ++m)
    if (keep[m])
      for (const char* axis : {"_x", "_y", "_z"}) r.names.push_back(track.markers[m] + axis);
  r.t.assign(track.t.begin() + first, track.t.begin() + first + length);
  r.y.resize(length, static_cast<Eigen::Index>(r.names.size()));
  for (int m = 0, c = 0; m < markers; ++m)
    if (keep[m]) {
      r.y.middleCols(c, 3) = xyz.block(first, 3 * m, length, 3);
      c += 3;
    }
  return out;
}

void add_dropouts(MarkerTrack& track, const DropoutSettings& s) {
  const int markers = static_cast<int>(track.markers.size());
  const int n = track.frames();
  if (markers == 0 || n < 8) return;
  std::mt19937_64 rng(s.seed);
  std::uniform_int_distribution<int> marker(0, markers - 1), frame(2, n - 3), length(1, std::max(1, s.max_gap_frames));
  for (int g = 0; g < s.gaps; ++g) {
    const int m = marker(rng), k = frame(rng), l = length(rng);
    for (int j = k; j < std::min(n - 2, k + l); ++j) track.xyz.block<1, 3>(j, 3 * m).setConstant(kNaN);
  }
  std::vector<int> swapped;  // frames: two swaps on neighbouring frames would be one two-frame swap
  for (int w = 0, tries = 0; w < s.swaps && markers > 1 && tries < 1000 * s.swaps; ++tries) {
    const int a = marker(rng), b = marker(rng), k = frame(rng);
    if (a == b || !seen(track.xyz, k, a) || !seen(track.xyz, k, b)) continue;
    if (std::any_of(swapped.begin(), swapped.end(), [k](int j) { return std::abs(j - k) <= 2; })) continue;
    bool neighbours = true;
    for (int j : {k - 1, k + 1}) neighbours = neighbours && seen(track.xyz, j, a) && seen(track.xyz, j, b);
    if (!neighbours) continue;
    const Eigen::RowVector3d xa = track.xyz.block<1, 3>(k, 3 * a);
    track.xyz.block<1, 3>(k, 3 * a) = track.xyz.block<1, 3>(k, 3 * b);
    track.xyz.block<1, 3>(k, 3 * b) = xa;
    swapped.push_back(k);
    ++w;
  }
}

std::string repair_summary(const MarkerRepairReport& rep) {
  std::string out;
  int filled = 0, frames = 0, dropped = 0;
  for (const MarkerRepairReport::Marker& m : rep.markers) {
    filled += m.gaps_filled;
    frames += m.frames_filled;
    dropped += m.dropped ? 1 : 0;
    if (m.unseen == 0 && m.swaps == 0) continue;
    out += fmt::format("  marker {}: unseen {} frames (longest gap {}), {} gap(s) filled ({} frames), {} swap(s){}\n",
                       m.name, m.unseen, m.longest_gap, m.gaps_filled, m.frames_filled, m.swaps,
                       m.dropped ? "; dropped: " + m.why : "");
  }
  if (out.empty() && rep.swaps == 0) return "";
  return out + fmt::format(
                   "markers: {} swap(s) undone, {} gap(s) of at most {} frames filled ({} frames), {} marker(s) "
                   "dropped, frames {}..{} kept\n",
                   rep.swaps, filled, rep.max_gap_frames, frames, dropped, rep.first_frame + 1, rep.last_frame + 1);
}

}  // namespace cdpr::host
