#include "cdpr/host/estimation/mocap_export.hpp"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <limits>
#include <sstream>

#include <fmt/format.h>

namespace cdpr::host {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr int kMaxMarkers = 1000;
constexpr long kMaxFrames = 10000000;

Error bad(std::string message) {
  return make_error(Status::kInvalidArgument, std::move(message));
}

std::string trim(const std::string& s) {
  const auto b = s.find_first_not_of(" \t\r\"");
  if (b == std::string::npos) return "";
  const auto e = s.find_last_not_of(" \t\r\"");
  return s.substr(b, e - b + 1);
}

std::vector<std::string> split(const std::string& line, char delimiter) {
  std::vector<std::string> cells;
  std::string cell;
  std::istringstream in(line);
  while (std::getline(in, cell, delimiter)) cells.push_back(trim(cell));
  if (!line.empty() && line.back() == delimiter) cells.push_back("");
  return cells;
}

std::vector<std::string> lines_of(const std::string& text) {
  std::vector<std::string> lines;
  std::istringstream in(text);
  std::string line;
  while (std::getline(in, line)) {
    if (!line.empty() && line.back() == '\r') line.pop_back();
    lines.push_back(line);
  }
  return lines;
}

// The delimiter a row uses: whichever of tab, comma and semicolon it holds most of.
char delimiter_of(const std::string& line) {
  const long tabs = std::count(line.begin(), line.end(), '\t');
  const long commas = std::count(line.begin(), line.end(), ',');
  const long semis = std::count(line.begin(), line.end(), ';');
  if (tabs >= commas && tabs >= semis && tabs > 0) return '\t';
  return semis > commas ? ';' : ',';
}

// A number; with ';' as the delimiter a decimal comma is read as a point (a European spreadsheet).
bool to_number(std::string cell, double& v, char delimiter) {
  if (cell.empty()) return false;
  if (delimiter == ';') std::replace(cell.begin(), cell.end(), ',', '.');
  errno = 0;
  char* end = nullptr;
  v = std::strtod(cell.c_str(), &end);
  return end == cell.c_str() + cell.size() && errno != ERANGE && std::isfinite(v);
}

std::string lower(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return s;
}

// The first cell of a line, lower case ("" for an empty line).
std::string first_cell(const std::string& line) {
  const std::vector<std::string> cells = split(line, delimiter_of(line));
  return cells.empty() ? "" : lower(cells[0]);
}

bool is_blank(const std::vector<std::string>& cells) {
  return std::all_of(cells.begin(), cells.end(), [](const std::string& c) { return c.empty(); });
}

// Metres per unit, 0 when the unit is not a length.
double metres_per(const std::string& unit) {
  const std::string u = lower(unit);
  if (u == "mm" || u == "millimeters" || u == "millimetres") return 1e-3;
  if (u == "cm" || u == "centimeters" || u == "centimetres") return 1e-2;
  if (u == "m" || u == "meters" || u == "metres") return 1.0;
  return 0.0;
}

// One data cell of a marker coordinate: a number, or NaN when empty (unseen).
Error read_cell(const std::vector<std::string>& cells, std::size_t c, char delimiter, int line_no,
                const std::string& what, double& v) {
  if (c >= cells.size() || cells[c].empty() || lower(cells[c]) == "null") {
    v = kNaN;
    return Error::ok();
  }
  if (!to_number(cells[c], v, delimiter))
    return bad(fmt::format("line {}, {}: '{}' is not a number", line_no, what, cells[c]));
  return Error::ok();
}

// A marker not seen in a frame is unseen in all three coordinates.
void mark_partial_unseen(MarkerTrack& t) {
  for (int k = 0; k < t.frames(); ++k)
    for (std::size_t m = 0; m < t.markers.size(); ++m)
      if (!t.seen(k, static_cast<int>(m))) t.xyz.block<1, 3>(k, 3 * m).setConstant(kNaN);
}

// ------------------------------------------------------------------------------------------------ Nexus
// The marker-name row: names at columns 2, 5, 8, … (each over its three columns).
Error nexus_markers(const std::vector<std::string>& names, const std::vector<std::string>& axes, int line_no,
                    std::vector<std::string>& markers) {
  if (axes.size() < 5 || lower(axes[0]) != "frame" || lower(axes[1]) != "sub frame")
    return bad(fmt::format("line {}: expected 'Frame, Sub Frame, X, Y, Z, ...' (Nexus trajectories)", line_no + 1));
  for (std::size_t c = 2; c + 2 < axes.size(); c += 3) {
    if (axes[c].empty() && axes[c + 1].empty() && axes[c + 2].empty()) break;  // trailing delimiters
    if (lower(axes[c]) != "x" || lower(axes[c + 1]) != "y" || lower(axes[c + 2]) != "z")
      return bad(fmt::format("line {}, column {}: expected X, Y, Z for each marker, found '{}', '{}', '{}'",
                             line_no + 1, c + 1, axes[c], axes[c + 1], axes[c + 2]));
    const std::string name = c < names.size() ? names[c] : "";
    if (name.empty())
      return bad(fmt::format("line {}, column {}: the marker name row has no name over this X, Y, Z", line_no, c + 1));
    markers.push_back(name);
  }
  if (markers.empty()) return bad(fmt::format("line {}: no marker columns", line_no + 1));
  if (markers.size() > kMaxMarkers) return bad(fmt::format("more than {} markers", kMaxMarkers));
  return Error::ok();
}

// Frames of a Nexus section from `first` (the first data line) to its end (a blank line, another
// section or the end): frames that the export skips are unseen for every marker.
Error nexus_frames(const std::vector<std::string>& lines, std::size_t first, char d, const std::vector<double>& scale,
                   MarkerTrack& t) {
  const std::size_t m = t.markers.size();
  std::vector<std::vector<double>> rows;
  long first_frame = 0, previous = 0;
  for (std::size_t i = first; i < lines.size(); ++i) {
    const std::vector<std::string> cells = split(lines[i], d);
    const int line_no = static_cast<int>(i) + 1;
    double frame = 0.0;
    if (is_blank(cells) || !to_number(cells[0], frame, d)) break;  // the section ends
    if (frame != std::floor(frame)) return bad(fmt::format("line {}: frame '{}' is not whole", line_no, cells[0]));
    double sub = 0.0;
    if (cells.size() > 1 && !cells[1].empty() && (!to_number(cells[1], sub, d) || sub != 0.0))
      return bad(fmt::format("line {}: sub frame '{}': trajectories have sub frame 0", line_no, cells[1]));
    for (std::size_t c = 2 + 3 * m; c < cells.size(); ++c)
      if (!cells[c].empty())
        return bad(fmt::format("line {}: {} cells, the header has {}", line_no, cells.size(), 2 + 3 * m));
    const long f = static_cast<long>(frame);
    if (rows.empty()) first_frame = previous = f - 1;
    if (f <= previous) return bad(fmt::format("line {}: frame {} does not follow frame {}", line_no, f, previous));
    if (f - first_frame > kMaxFrames) return bad(fmt::format("line {}: more than {} frames", line_no, kMaxFrames));
    for (long skipped = previous + 1; skipped < f; ++skipped) rows.emplace_back(3 * m, kNaN);
    std::vector<double> row(3 * m);
    for (std::size_t c = 0; c < 3 * m; ++c) {
      const std::string what = fmt::format("{} {}", t.markers[c / 3], "XYZ"[c % 3]);
      if (const Error e = read_cell(cells, c + 2, d, line_no, what, row[c])) return e;
      row[c] *= scale[c];
    }
    rows.push_back(std::move(row));
    previous = f;
  }
  t.t.resize(rows.size());
  t.xyz.resize(static_cast<Eigen::Index>(rows.size()), static_cast<Eigen::Index>(3 * m));
  for (std::size_t k = 0; k < rows.size(); ++k) {
    t.t[k] = static_cast<double>(k) / t.rate;
    for (std::size_t c = 0; c < 3 * m; ++c) t.xyz(k, c) = rows[k][c];
  }
  return Error::ok();
}

Result<MarkerTrack> parse_nexus(const std::vector<std::string>& lines) {
  std::size_t s = 0;  // the Trajectories line
  while (s < lines.size() && first_cell(lines[s]) != "trajectories") ++s;
  if (s == lines.size()) return bad("no 'Trajectories' section (export the trajectories from Nexus)");
  if (s + 4 >= lines.size()) return bad(fmt::format("line {}: the Trajectories section ends in its header", s + 1));
  const char d = delimiter_of(lines[s + 3]);
  MarkerTrack t;
  t.format = "nexus";
  const std::vector<std::string> rate_row = split(lines[s + 1], d);
  const std::string rate = rate_row.empty() ? "" : rate_row[0];
  if (!to_number(rate, t.rate, d) || !(t.rate > 0.0))
    return bad(fmt::format("line {}: the rate '{}' is not a positive number (Hz)", s + 2, rate));
  const int names_line = static_cast<int>(s) + 3;
  if (const Error e = nexus_markers(split(lines[s + 2], d), split(lines[s + 3], d), names_line, t.markers)) return e;
  const std::size_t m = t.markers.size();
  std::vector<double> scale(3 * m, 1e-3);  // Nexus writes mm
  std::size_t first = s + 4;
  const std::vector<std::string> units = split(lines[s + 4], d);
  double probe = 0.0;
  if (!units.empty() && !to_number(units[0], probe, d)) {  // the units row
    for (std::size_t c = 0; c < 3 * m; ++c) {
      const std::string u = c + 2 < units.size() ? units[c + 2] : "";
      scale[c] = u.empty() ? 1e-3 : metres_per(u);
      if (scale[c] == 0.0)
        return bad(fmt::format("line {}, column {}: unit '{}' is not a length (mm, cm, m)", s + 5, c + 3, u));
    }
    ++first;
  }
  if (const Error e = nexus_frames(lines, first, d, scale, t)) return e;
  if (t.frames() == 0) return bad(fmt::format("line {}: the Trajectories section has no frames", first + 1));
  mark_partial_unseen(t);
  return t;
}

// ----------------------------------------------------------------------------------------------- Motive
Result<MarkerTrack> parse_motive(const std::vector<std::string>& lines) {
  const std::vector<std::string> meta = split(lines[0], ',');
  MarkerTrack t;
  t.format = "motive";
  double scale = 0.0;
  for (std::size_t c = 0; c + 1 < meta.size(); ++c) {
    if (meta[c] == "Export Frame Rate" || (meta[c] == "Capture Frame Rate" && !(t.rate > 0.0)))
      to_number(meta[c + 1], t.rate, ',');
    if (meta[c] == "Length Units") scale = metres_per(meta[c + 1]);
  }
  if (!(t.rate > 0.0)) return bad("line 1: no 'Export Frame Rate' (Motive CSV)");
  if (scale == 0.0) return bad("line 1: no 'Length Units' in Meters, Centimeters or Millimeters (Motive CSV)");
  std::size_t h = 1;  // the "Frame, Time" row
  while (h < lines.size() && h < 16) {
    const std::vector<std::string> c = split(lines[h], ',');
    if (c.size() > 1 && lower(c[0]) == "frame" && lower(c[1]).rfind("time", 0) == 0) break;
    ++h;
  }
  if (h >= lines.size() || h >= 16 || h < 3) return bad("no 'Frame, Time (Seconds), ...' row (Motive CSV)");
  std::vector<std::string> type, name;
  for (std::size_t i = 1; i < h; ++i) {
    const std::vector<std::string> c = split(lines[i], ',');
    if (c.size() > 1 && c[1] == "Type") type = c;
    if (c.size() > 1 && c[1] == "Name") name = c;
  }
  const std::vector<std::string> what = split(lines[h - 1], ','), axes = split(lines[h], ',');
  std::vector<std::size_t> columns;  // each marker's X column
  for (std::size_t c = 2; c + 2 < axes.size() && c < type.size() && c < name.size() && c < what.size(); ++c)
    if ((type[c] == "Marker" || type[c] == "Rigid Body Marker") && what[c] == "Position" && axes[c] == "X" &&
        axes[c + 1] == "Y" && axes[c + 2] == "Z") {
      columns.push_back(c);
      t.markers.push_back(name[c]);
    }
  if (t.markers.empty()) return bad(fmt::format("line {}: no Marker Position X, Y, Z columns (Motive CSV)", h + 1));
  const std::size_t m = t.markers.size();
  std::vector<std::vector<double>> rows;
  for (std::size_t i = h + 1; i < lines.size(); ++i) {
    const std::vector<std::string> cells = split(lines[i], ',');
    if (is_blank(cells)) continue;
    const int line_no = static_cast<int>(i) + 1;
    std::vector<double> row(3 * m + 1);
    if (cells.size() < 2 || !to_number(cells[1], row[0], ','))
      return bad(fmt::format("line {}: the time '{}' is not a number", line_no, cells.size() > 1 ? cells[1] : ""));
    for (std::size_t k = 0; k < m; ++k)
      for (std::size_t a = 0; a < 3; ++a) {
        const std::string label = fmt::format("{} {}", t.markers[k], "XYZ"[a]);
        if (const Error e = read_cell(cells, columns[k] + a, ',', line_no, label, row[1 + 3 * k + a])) return e;
        row[1 + 3 * k + a] *= scale;
      }
    rows.push_back(std::move(row));
    if (static_cast<long>(rows.size()) > kMaxFrames) return bad(fmt::format("more than {} frames", kMaxFrames));
  }
  t.t.resize(rows.size());
  t.xyz.resize(static_cast<Eigen::Index>(rows.size()), static_cast<Eigen::Index>(3 * m));
  for (std::size_t k = 0; k < rows.size(); ++k) {
    t.t[k] = rows[k][0] - rows[0][0];
    for (std::size_t c = 0; c < 3 * m; ++c) t.xyz(k, c) = rows[k][c + 1];
  }
  mark_partial_unseen(t);
  return t;
}

// --------------------------------------------------------------------------------------------- Qualisys
Result<MarkerTrack> parse_qualisys(const std::vector<std::string>& lines) {
  MarkerTrack t;
  t.format = "qualisys";
  std::size_t i = 0;
  for (; i < lines.size(); ++i) {
    const std::vector<std::string> c = split(lines[i], '\t');
    double probe = 0.0;
    if (c.empty() || to_number(c[0], probe, '\t') || lower(c[0]) == "frame") break;
    if (c[0] == "FREQUENCY" && c.size() > 1) to_number(c[1], t.rate, '\t');
    if (c[0] == "DATA_INCLUDED" && c.size() > 1 && c[1] != "3D")
      return bad(fmt::format("line {}: DATA_INCLUDED {}: only 3D marker exports are read", i + 1, c[1]));
    if (c[0] == "MARKER_NAMES")
      for (std::size_t k = 1; k < c.size(); ++k)
        if (!c[k].empty()) t.markers.push_back(c[k]);
  }
  if (!(t.rate > 0.0)) return bad("no FREQUENCY line (Qualisys TSV)");
  if (t.markers.empty()) return bad("no MARKER_NAMES line (Qualisys TSV)");
  const std::size_t m = t.markers.size();
  bool frame_and_time = false;
  if (i < lines.size() && first_cell(lines[i]) == "frame") {
    frame_and_time = true;
    ++i;
  }
  std::vector<std::vector<double>> rows;
  for (; i < lines.size(); ++i) {
    const std::vector<std::string> cells = split(lines[i], '\t');
    if (is_blank(cells)) continue;
    const int line_no = static_cast<int>(i) + 1;
    if (rows.empty() && !frame_and_time) frame_and_time = cells.size() >= 3 * m + 2;
    const std::size_t off = frame_and_time ? 2 : 0;
    std::vector<double> row(3 * m + 1, static_cast<double>(rows.size()) / t.rate);
    if (frame_and_time && (cells.size() < 2 || !to_number(cells[1], row[0], '\t')))
      return bad(fmt::format("line {}: the time is not a number", line_no));
    for (std::size_t c = 0; c < 3 * m; ++c)
      if (const Error e = read_cell(cells, off + c, '\t', line_no, fmt::format("{} {}", t.markers[c / 3], "XYZ"[c % 3]),
                                    row[1 + c]))
        return e;
    for (std::size_t k = 0; k < m; ++k)  // QTM writes an unseen marker as 0 0 0
      if (row[1 + 3 * k] == 0.0 && row[2 + 3 * k] == 0.0 && row[3 + 3 * k] == 0.0)
        row[1 + 3 * k] = row[2 + 3 * k] = row[3 + 3 * k] = kNaN;
    rows.push_back(std::move(row));
    if (static_cast<long>(rows.size()) > kMaxFrames) return bad(fmt::format("more than {} frames", kMaxFrames));
  }
  t.t.resize(rows.size());
  t.xyz.resize(static_cast<Eigen::Index>(rows.size()), static_cast<Eigen::Index>(3 * m));
  for (std::size_t k = 0; k < rows.size(); ++k) {
    t.t[k] = rows[k][0] - rows[0][0];
    for (std::size_t c = 0; c < 3 * m; ++c) t.xyz(k, c) = 1e-3 * rows[k][c + 1];  // QTM writes mm
  }
  mark_partial_unseen(t);
  return t;
}

}  // namespace

bool MarkerTrack::seen(int frame, int marker) const {
  return std::isfinite(xyz(frame, 3 * marker)) && std::isfinite(xyz(frame, 3 * marker + 1)) &&
         std::isfinite(xyz(frame, 3 * marker + 2));
}

std::string detect_export_format(const std::string& text) {
  const std::vector<std::string> lines = lines_of(text.substr(0, std::min<std::size_t>(text.size(), 1 << 16)));
  for (const std::string& line : lines) {
    const std::string first = first_cell(line);
    if (first.empty()) continue;
    if (first == "trajectories" || first == "devices" || first == "model outputs" || first == "joints" ||
        first == "segments")
      return "nexus";
    if (first == "format version") return "motive";
    if (first == "no_of_frames" || first == "file_version" || first == "no_of_cameras") return "qualisys";
    return "record";
  }
  return "record";
}

Result<MarkerTrack> parse_mocap_export(const std::string& text) {
  const std::string format = detect_export_format(text);
  const std::vector<std::string> lines = lines_of(text);
  Result<MarkerTrack> t = format == "nexus"      ? parse_nexus(lines)
                          : format == "motive"   ? parse_motive(lines)
                          : format == "qualisys" ? parse_qualisys(lines)
                                                 : Result<MarkerTrack>(bad("not a Nexus, Motive or Qualisys export"));
  if (!t) return t;
  if (t->frames() < 2) return bad(fmt::format("{} export: fewer than two frames", format));
  for (int k = 1; k < t->frames(); ++k)
    if (!(t->t[k] > t->t[k - 1]))
      return bad(fmt::format("{} export, frame {}: the time does not increase", format, k + 1));
  return t;
}

std::string format_nexus_trajectories(const MarkerTrack& track, char d) {
  std::string out = "Trajectories\n" + fmt::format("{:g}\n", track.rate);
  std::string names = fmt::format("{}", d), axes = fmt::format("Frame{}Sub Frame", d), units = fmt::format("{}", d);
  for (const std::string& m : track.markers) {
    names += fmt::format("{}{}{}{}", d, m, d, d);
    axes += fmt::format("{}X{}Y{}Z", d, d, d);
    units += fmt::format("{}mm{}mm{}mm", d, d, d);
  }
  out += names + "\n" + axes + "\n" + units + "\n";
  for (int k = 0; k < track.frames(); ++k) {
    out += fmt::format("{}{}0", k + 1, d);
    for (Eigen::Index c = 0; c < track.xyz.cols(); ++c)
      out += std::isfinite(track.xyz(k, c)) ? fmt::format("{}{:.6f}", d, 1e3 * track.xyz(k, c)) : std::string(1, d);
    out += "\n";
  }
  return out;
}

Result<MarkerTrack> marker_track_from_record(const OscillationRecord& r) {
  if (r.channels() == 0 || r.channels() % 3 != 0) return bad("the record's channels are not x, y, z triples");
  MarkerTrack t;
  t.format = "nexus";
  for (int c = 0; c < r.channels(); c += 3) {
    const std::string& n = r.names[c];
    if (n.size() < 3 || n.substr(n.size() - 2) != "_x")
      return bad(fmt::format("channel {}: expected <marker>_x, _y, _z", n));
    t.markers.push_back(n.substr(0, n.size() - 2));
  }
  t.rate = 1.0 / r.sample_period();
  t.t.resize(r.samples());
  for (int k = 0; k < r.samples(); ++k) t.t[k] = r.t[k] - r.t[0];
  t.xyz = r.y;
  return t;
}

}  // namespace cdpr::host
