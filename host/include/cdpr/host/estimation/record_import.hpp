// The one door through which an oscillation record comes in: the file's format detected (a Nexus,
// Motive or Qualisys export, or the project's plain record, mocap_export.hpp), a marker export's
// swaps, gaps and lost markers repaired and counted (marker_repair.hpp).
#pragma once

#include <string>

#include "cdpr/host/error.hpp"
#include "cdpr/host/estimation/marker_repair.hpp"
#include "cdpr/host/estimation/oscillation_record.hpp"

namespace cdpr::host {

struct ImportedRecord {
  OscillationRecord record;
  std::string format;         // "nexus", "motive", "qualisys" or "record"
  MarkerRepairReport repair;  // empty for a plain record (nothing repaired)
};

// The record in `text` (`source` names it in messages).
Result<ImportedRecord> import_record(const std::string& text, const std::string& source,
                                     const MarkerRepairOptions& options = {});
// The same from a file; kInvalidArgument naming the path.
Result<ImportedRecord> read_oscillation_file(const std::string& path, const MarkerRepairOptions& options = {});

}  // namespace cdpr::host
