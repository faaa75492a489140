#include "cdpr/host/lcm/command_decode.hpp"

#include <cmath>
#include <cstdint>
#include <cstdio>

#include "cdpr/host/auth/command_auth.hpp"
#include "cdpr/host/lcm/move_bounds.hpp"

namespace cdpr::host {

namespace {

// lcm-gen 1.3.1 decodes a string of declared length L as assign(p, L − 1) after checking only
// L ≤ what is left: L ≤ 0 throws std::length_error out of decode() (the fuzzer found it), which
// would end the program from a single malformed datagram. The layout (the strings' lengths) is
// walked first, on the raw bytes (auth::command_layout), and must end exactly with the MAC.
bool well_formed(const void* data, int size) {
  if (size > auth::kMaxCommandBytes) return false;
  const auth::Layout l = auth::command_layout(static_cast<const std::uint8_t*>(data), size);
  return l.ok && l.end == size;
}

// Text from the wire, echoed into events and the journal: at most 24 bytes, anything but printable
// ASCII as \xNN (no escape sequences, no line breaks), and "..." when cut.
std::string echo(const std::string& s) {
  std::string out;
  const std::size_t n = s.size() < 24 ? s.size() : 24;
  for (std::size_t i = 0; i < n; ++i) {
    const unsigned char c = static_cast<unsigned char>(s[i]);
    if (c >= 0x20 && c < 0x7f && c != '\\' && c != '\'') {
      out += static_cast<char>(c);
    } else {
      char b[5];
      std::snprintf(b, sizeof b, "\\x%02x", c);
      out += b;
    }
  }
  if (s.size() > n) out += "... (" + std::to_string(s.size()) + " bytes)";
  return out;
}

// A number of a goal against its bound, named: "" when inside.
std::string out_of_bounds(const char* name, double v, double lo, double hi, const char* unit) {
  if (v >= lo && v <= hi) return "";
  char b[160];
  std::snprintf(b, sizeof b, "%s = %g%s is outside its bound [%g, %g]%s", name, v, unit, lo, hi, unit);
  return b;
}

}  // namespace

Error decode_command(const void* data, int size, int cables, const MoveDefaults& defaults, cdpr::command_t& cmd,
                     MoveRequest& req) {
  if (size < 0 || !data || !well_formed(data, size) || cmd.decode(data, 0, size) < 0)
    return make_error(Status::kInvalidArgument, "a malformed message (not a cdpr.command_t of this version)");
  if (cmd.command != cdpr::command_t::MOVE) {
    if (cmd.command < cdpr::command_t::STOP || cmd.command > cdpr::command_t::ENABLE)
      return make_error(Status::kInvalidArgument, "unknown command " + std::to_string(cmd.command));
    return Error::ok();
  }
  Vec6<double> goal;
  for (int k = 0; k < 6; ++k) goal[k] = cmd.goal[k];
  if (!goal.allFinite() || !std::isfinite(cmd.T) || !std::isfinite(cmd.alpha))
    return make_error(Status::kNotFinite, "the goal or the law's parameters are not finite numbers");
  // The program's controlled coordinates (--controlled), else the robot's default.
  CoordinateSplit controlled = defaults.controlled;
  if (controlled.n != cables && default_controlled_split(cables, controlled) != Status::kOk)
    return make_error(Status::kInvalidArgument, "no controlled coordinates for " + std::to_string(cables) + " cables");
  req = defaults.request(Vec6<double>::Zero(), goal, controlled);
  if (!cmd.law.empty() && !parse_law_kind(cmd.law.c_str(), req.kind))
    return make_error(Status::kInvalidArgument, "unknown law '" + echo(cmd.law) + "' (std, is, std-long)");
  if (!cmd.shaper.empty() && !parse_shaper_kind(cmd.shaper.c_str(), req.shaper)) {
    std::string kinds;
    for (ShaperKind k : kShaperKinds) kinds += std::string(kinds.empty() ? "" : ", ") + shaper_kind_name(k);
    return make_error(Status::kInvalidArgument, "unknown shaper '" + echo(cmd.shaper) + "' (" + kinds + ")");
  }
  // 0 = the program's default; anything else within the bounds (each named when not).
  namespace b = bounds;
  if (cmd.T != 0.0) req.T = cmd.T;
  if (cmd.alpha != 0.0) req.alpha = cmd.alpha;
  std::string why;
  for (int k = 0; k < 6 && why.empty(); ++k) {
    const char* names[6] = {"goal x", "goal y", "goal z", "goal e1", "goal e2", "goal e3"};
    why = out_of_bounds(names[k], goal[k], -b::kMaxCoordinate, b::kMaxCoordinate, "");
  }
  if (why.empty()) why = out_of_bounds("T", req.T, b::kMinT, b::kMaxT, " s");
  if (why.empty()) why = out_of_bounds("alpha", req.alpha, b::kMinAlpha, b::kMaxAlpha, "");
  if (why.empty()) why = out_of_bounds("jerk time", req.jerk_time, 0.0, std::fmin(b::kMaxJerkTime, req.T), " s");
  if (why.empty()) why = out_of_bounds("tolerance", req.v_tol, b::kMinTolerance, b::kMaxTolerance, "");
  return why.empty() ? Error::ok() : make_error(Status::kOutOfRange, why);
}

}  // namespace cdpr::host
