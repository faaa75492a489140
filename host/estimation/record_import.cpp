#include "cdpr/host/estimation/record_import.hpp"

#include <fstream>
#include <sstream>

#include "cdpr/host/estimation/mocap_export.hpp"

namespace cdpr::host {

Result<ImportedRecord> import_record(const std::string& text, const std::string& source,
                                     const MarkerRepairOptions& options) {
  ImportedRecord out;
  out.format = detect_export_format(text);
  if (out.format == "record") {
    Result<OscillationRecord> r = parse_record_csv(text);
    if (!r) return make_error(r.error().status, source + ": " + r.error().message);
    out.record = std::move(r).value();
    return out;
  }
  Result<MarkerTrack> track = parse_mocap_export(text);
  if (!track) return make_error(track.error().status, source + ": " + track.error().message);
  Result<RepairedRecord> repaired = repair_markers(*track, options);
  if (!repaired)
    return make_error(repaired.error().status, source + " (" + out.format + "): " + repaired.error().message);
  out.record = std::move(repaired->record);
  out.repair = std::move(repaired->report);
  return out;
}

Result<ImportedRecord> read_oscillation_file(const std::string& path, const MarkerRepairOptions& options) {
  std::ifstream f(path);
  if (!f) return make_error(Status::kInvalidArgument, path + ": cannot open");
  std::stringstream ss;
  ss << f.rdbuf();
  return import_record(ss.str(), path, options);
}

}  // namespace cdpr::host
