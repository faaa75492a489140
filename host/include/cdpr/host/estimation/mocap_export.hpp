// Motion-capture exports as the lab's software writes them, read into marker tracks (every marker's
// position per frame, or nothing where the cameras did not see it), and the project's records read
// through the same door. Formats read (the first lines tell which):
//   - Vicon Nexus "Trajectories" (CSV or tab-separated; other sections such as Devices skipped):
//       Trajectories / the rate / a marker-name row (each name over its three columns) /
//       Frame, Sub Frame, X, Y, Z, … / a units row (mm) / one row per frame, an empty cell where unseen.
//   - OptiTrack Motive CSV: a "Format Version, …, Export Frame Rate, R, …, Length Units, U" row, then the
//       Type / Name / ID / Position rows and "Frame, Time (Seconds), X, Y, Z, …"; the Marker (or Rigid Body
//       Marker) position columns are read, empty cells unseen.
//   - Qualisys QTM TSV (3D): NO_OF_FRAMES … FREQUENCY … MARKER_NAMES lines, then rows of X Y Z per
//       marker (after Frame and Time when exported with them), mm; empty, NULL or an exact 0 0 0 unseen.
//   - the project's own record: a header row, time (s) first, then channels (oscillation_record.hpp).
// Host code: `cdpr estimate` reads, `cdpr experiment --format nexus` writes.
#pragma once

#include <string>
#include <vector>

#include <Eigen/Core>

#include "cdpr/host/error.hpp"
#include "cdpr/host/estimation/oscillation_record.hpp"

namespace cdpr::host {

// Markers as a motion-capture system tracked them.
struct MarkerTrack {
  std::string format;                // "nexus", "motive", "qualisys"
  std::vector<std::string> markers;  // names, as exported ("platform:points1")
  double rate = 0.0;                 // Hz, the export's frame rate
  std::vector<double> t;             // s per frame (from the first frame)
  Eigen::MatrixXd xyz;               // frames × 3·markers, metres; NaN where the marker was not seen

  int frames() const { return static_cast<int>(t.size()); }
  bool seen(int frame, int marker) const;
};

// Which export a text is: "nexus", "motive", "qualisys" or "record" (the project's plain CSV).
std::string detect_export_format(const std::string& text);

// A Nexus, Motive or Qualisys export (detected). kInvalidArgument naming the line for a layout that
// is not one of them, a cell that is not a number, units that are not lengths.
Result<MarkerTrack> parse_mocap_export(const std::string& text);

// The Nexus trajectories export of a track (positions written in mm, unseen markers as empty cells),
// `delimiter` ',' or '\t'.
std::string format_nexus_trajectories(const MarkerTrack& track, char delimiter = ',');

// The markers of a record whose channels come in x, y, z triples named `<marker>_x`, `_y`, `_z`
// (what `cdpr experiment` writes), in metres; the format is left "nexus".
Result<MarkerTrack> marker_track_from_record(const OscillationRecord& record);

}  // namespace cdpr::host
