// From a marker track as the cameras gave it to a record the estimators can take: one-frame label
// swaps undone, short gaps filled, and what cannot be filled honestly left out, every step counted.
//   - A swap: at frame k, two markers each lie near the other's position interpolated from frames
//     k−1 and k+1 (the swapped distances 4× shorter than the unswapped): their labels are exchanged.
//   - A gap (a run of unseen frames) of at most `max_gap` seconds inside the record is filled by the
//     cubic through two seen frames on each side (the line through one each when only one is seen).
//     A 2 Hz swing at 100 Hz moves 20 mm per frame: a straight line across 0.1 s would be off by
//     millimetres, the cubic by tens of micrometres.
//   - Longer gaps are never filled: a marker whose long gaps cost the record more than 10 % of its
//     usable length is dropped; the record is then cut to the longest run of frames in which every
//     remaining marker is seen.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "cdpr/host/error.hpp"
#include "cdpr/host/estimation/mocap_export.hpp"
#include "cdpr/host/estimation/oscillation_record.hpp"

namespace cdpr::host {

struct MarkerRepairOptions {
  double max_gap = 0.1;   // s: the longest run of unseen frames that is filled
  bool fix_swaps = true;  // undo one-frame label swaps
};

struct MarkerRepairReport {
  struct Marker {
    std::string name;
    int unseen = 0;         // frames not seen, as exported
    int swaps = 0;          // frames whose label was exchanged with another marker's
    int gaps_filled = 0;    // runs filled
    int frames_filled = 0;  // frames filled
    int longest_gap = 0;    // frames, the longest run not seen (filled or not)
    bool dropped = false;   // left out of the record (`why`)
    std::string why;
  };
  std::vector<Marker> markers;
  int swaps = 0;        // swap events (each exchanges two markers' labels at one frame)
  int first_frame = 0;  // the record's frames in the track, [first_frame, last_frame] (from 0)
  int last_frame = -1;
  int max_gap_frames = 0;  // max_gap in frames at the track's rate
};

struct RepairedRecord {
  OscillationRecord record;  // channels <marker>_x, _y, _z (m), time from the track
  MarkerRepairReport report;
};

// kInvalidArgument for bad options, or when no run of at least kMinRecordSamples frames has a marker
// seen throughout (the message says how long the best one was).
Result<RepairedRecord> repair_markers(const MarkerTrack& track, const MarkerRepairOptions& options = {});

// What a camera system does to a clean track, for tests and `cdpr experiment`: `gaps` runs of 1 to
// `max_gap_frames` unseen frames on random markers, and `swaps` one-frame label swaps of two random
// markers (at frames whose neighbours are seen, at least 3 frames apart).
struct DropoutSettings {
  int gaps = 0;
  int max_gap_frames = 5;
  int swaps = 0;
  std::uint64_t seed = 1;
};
void add_dropouts(MarkerTrack& track, const DropoutSettings& settings);

// One line per marker that needed anything, and a summary line ("" when nothing was done).
std::string repair_summary(const MarkerRepairReport& report);

}  // namespace cdpr::host
