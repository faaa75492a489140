#include "cdpr/host/control/event_text.hpp"

#include <cmath>
#include <cstdio>

#include "cdpr/bus/drive_master.hpp"
#include "cdpr/control/winch_controller.hpp"

namespace cdpr::host {
namespace {

std::string hex(std::uint32_t v, int digits) {
  char b[16];
  std::snprintf(b, sizeof b, "0x%0*X", digits, v);
  return b;
}

std::string number(double v, const char* unit, int decimals = 3) {
  char b[64];
  std::snprintf(b, sizeof b, "%.*f %s", decimals, v, unit);
  return b;
}

// Where a following-error window comes from (bus::following_window), in the options' words.
constexpr const char* kFollowingWindowSource =
    "the window is the robot file's winch.following_error, or, left out, twice the lag of 3 periods (--rate) at "
    "--max-cable-speed, at least 20 mm";

std::string cable_name(const Robot& robot, int cable) {
  if (cable < 0 || cable >= robot.n) return "the whole bus";
  return std::string("cable ") + robot.cables[cable].name;
}

const char* unit_of(Status s) {
  return s == Status::kSpeedLimit ? "m/s" : s == Status::kAccelerationLimit ? "m/s^2" : "";
}

}  // namespace

std::string emcy_text(std::uint16_t code) {
  struct Known {
    std::uint16_t code;
    const char* text;
  };
  static const Known kKnown[] = {
      {0x0000, "error reset or no error"},
      {0x1000, "generic error"},
      {0x2310, "continuous over-current"},
      {0x2320, "short circuit"},
      {0x3110, "mains over-voltage"},
      {0x3210, "DC link over-voltage"},
      {0x3220, "DC link under-voltage"},
      {0x4210, "excess temperature of the device"},
      {0x4310, "excess temperature of the drive"},
      {0x5112, "supply voltage too low"},
      {0x6100, "internal software error"},
      {0x7121, "motor blocked"},
      {0x7300, "sensor error"},
      {0x7305, "incremental sensor 1 fault"},
      {0x8110, "CAN overrun (objects lost)"},
      {0x8120, "CAN in error passive mode"},
      {0x8130, "heartbeat or life guard error"},
      {0x8140, "recovered from bus off"},
      {0x8210, "PDO not processed: length error"},
      {0x8611, "following error"},
      {0x8612, "reference limit"},
      {0xFF00, "device specific"},
  };
  for (const Known& k : kKnown)
    if (k.code == code) return hex(code, 4) + " " + k.text;
  const char* family = "unknown class";
  switch (code >> 12) {
    case 0x1:
      family = "generic";
      break;
    case 0x2:
      family = "current";
      break;
    case 0x3:
      family = "voltage";
      break;
    case 0x4:
      family = "temperature";
      break;
    case 0x5:
      family = "device hardware";
      break;
    case 0x6:
      family = "device software";
      break;
    case 0x7:
      family = "additional modules (motor, sensor)";
      break;
    case 0x8:
      family = "monitoring (communication, control)";
      break;
    case 0x9:
      family = "external error";
      break;
    case 0xF:
      family = "additional functions or device specific";
      break;
  }
  return hex(code, 4) + " (" + family + ")";
}

std::string sdo_abort_text(std::uint32_t code) {
  struct Known {
    std::uint32_t code;
    const char* text;
  };
  static const Known kKnown[] = {
      {0x05030000, "toggle bit not alternated"},
      {0x05040000, "SDO protocol timed out"},
      {0x05040001, "command specifier not valid or unknown"},
      {0x06010000, "unsupported access to an object"},
      {0x06010001, "attempt to read a write-only object"},
      {0x06010002, "attempt to write a read-only object"},
      {0x06020000, "object does not exist in the object dictionary"},
      {0x06040041, "object cannot be mapped to the PDO"},
      {0x06040042, "the mapped objects would exceed the PDO length"},
      {0x06070010, "data type does not match, length of service parameter does not match"},
      {0x06090011, "sub-index does not exist"},
      {0x06090030, "invalid value for parameter"},
      {0x06090031, "value of parameter written too high"},
      {0x06090032, "value of parameter written too low"},
      {0x08000000, "general error"},
      {0x08000020, "data cannot be transferred or stored to the application"},
      {0x08000022, "data cannot be transferred because of the present device state"},
  };
  for (const Known& k : kKnown)
    if (k.code == code) return hex(code, 8) + " " + k.text;
  return hex(code, 8) + " (unknown abort code)";
}

std::string refusal_text(const Robot& robot, const control::MoveReport& r, const char* speed_option,
                         const char* accel_option) {
  char b[512];
  if (r.status == Status::kOk) return "";
  if (r.status == Status::kSlackCable && r.tensions.worst_cable >= 0) {
    const double minimum = r.tensions.required;
    if (r.tensions.elastic && r.tensions.min_tension[r.tensions.worst_cable] >= 0.0)
      std::snprintf(b, sizeof b,
                    "cable %s would drop to %.2f N at t = %.3f s (elastic cables; below the minimum tension plus "
                    "the elastic model's margin, %.2f N)",
                    robot.cables[r.tensions.worst_cable].name, r.tensions.min_tension[r.tensions.worst_cable],
                    r.tensions.worst_time, minimum);
    else
      std::snprintf(b, sizeof b, "cable %s would drop to %.2f N at t = %.3f s (%sbelow the minimum tension)",
                    robot.cables[r.tensions.worst_cable].name, r.tensions.min_tension[r.tensions.worst_cable],
                    r.tensions.worst_time, r.tensions.elastic ? "elastic cables; " : "");
    return b;
  }
  if ((r.status == Status::kSpeedLimit || r.status == Status::kAccelerationLimit) && r.violation.cable >= 0) {
    const bool speed = r.status == Status::kSpeedLimit;
    const char* option = speed ? speed_option : accel_option;
    std::snprintf(b, sizeof b, "cable %s would %s %.3f %s at t = %.3f s, over the winch limit of %.3f %s%s%s%s",
                  robot.cables[r.violation.cable].name, speed ? "run at" : "accelerate at",
                  std::fabs(r.violation.value), speed ? "m/s" : "m/s^2", r.violation.at, r.violation.limit,
                  speed ? "m/s" : "m/s^2", *option ? " (" : "", option, *option ? ", or a longer --T)" : "");
    return b;
  }
  if (r.status == Status::kFollowingError && r.following.worst_cable >= 0) {
    const int i = r.following.worst_cable;
    std::snprintf(b, sizeof b,
                  "cable %s would trail its target by %.1f mm at t = %.3f s, over its following-error window of %.1f "
                  "mm (%s; or a longer --T)",
                  robot.cables[i].name, r.peaks.following[i] * 1e3, r.peaks.following_at[i],
                  r.following.window[i] * 1e3, kFollowingWindowSource);
    return b;
  }
  return status_message(r.status);
}

std::string describe(const control::Event& e, const Robot& robot) {
  using control::EventCode;
  const std::string at = number(e.at, "s");
  switch (e.code) {
    case EventCode::kStateChanged:
      return std::string("controller: ") +
             control::controller_state_name(static_cast<control::ControllerState>(e.detail)) + " -> " +
             control::controller_state_name(static_cast<control::ControllerState>(e.detail2));
    case EventCode::kMasterStateChanged:
      return std::string("master: ") + bus::master_state_name(static_cast<bus::MasterState>(e.detail)) + " -> " +
             bus::master_state_name(static_cast<bus::MasterState>(e.detail2));
    case EventCode::kFault: {
      if (e.status == Status::kFault) {
        const auto cause = static_cast<bus::FaultCause>(e.detail);
        std::string detail;
        if (cause == bus::FaultCause::kEmergency)
          detail = ", EMCY " + emcy_text(static_cast<std::uint16_t>(e.detail2));
        else if (cause == bus::FaultCause::kSdoAbort)
          detail = ", " + sdo_abort_text(e.detail2);
        else if (cause == bus::FaultCause::kFollowingError)
          detail = ", " + std::to_string(e.detail2) + " counts = " + number(e.value * 1e3, "mm", 1) +
                   ", over its window of " + number(e.limit * 1e3, "mm", 1) + ": " + kFollowingWindowSource;
        else if (cause == bus::FaultCause::kStatuswordFault)
          detail = ", statusword " + hex(e.detail2, 4);
        else if (cause == bus::FaultCause::kHeartbeatTimeout)
          detail = ", silent for " + number(e.detail2 * 1e-6, "s");
        else if (e.detail2 != 0)
          detail = ", detail " + hex(e.detail2, 1);
        return std::string("fault: ") + bus::fault_cause_name(cause) + " (" + cable_name(robot, e.cable) + detail +
               "); every drive quick-stopped";
      }
      if (e.status == Status::kSpeedLimit || e.status == Status::kAccelerationLimit)
        return std::string("fault: ") + status_message(e.status) + " (" + cable_name(robot, e.cable) + ": " +
               number(e.value, unit_of(e.status)) + " against " + number(e.limit, unit_of(e.status)) + " at " + at +
               "); every drive quick-stopped";
      return std::string("fault: the setpoint stream stopped: ") + status_message(e.status) + " at " + at +
             "; every drive quick-stopped";
    }
    case EventCode::kMoveStarted:
      return "move started (" + number(e.value, "s") + ")";
    case EventCode::kMoveRefused:
      if (e.status == Status::kStartMismatch)
        return "move refused: " + cable_name(robot, e.cable) + " is " + number(e.value * 1e3, "mm") +
               " from the plan's start length (tolerance " + number(e.limit * 1e3, "mm") + ")";
      return std::string("move refused: ") + status_message(e.status);
    case EventCode::kMoveCompleted:
      return "move complete after " + number(e.value, "s") + ": holding at the lengths reached";
    case EventCode::kMoveAborted:
      if (e.status == Status::kOk && e.detail == static_cast<std::uint32_t>(control::Command::kShutdown))
        return "move aborted at " + at + ": shutdown requested";
      return "move aborted at " + at + ": " + status_message(e.status);
    case EventCode::kStopStarted:
      return "stop requested at " + at + ": shaped stop along the path, at rest at " + number(e.value, "s");
    case EventCode::kQuickStop:
      return "quick stop requested: every drive quick-stopped";
    case EventCode::kFaultReset:
      return "fault reset: re-enabling the drives at their positions";
    case EventCode::kShutdown:
      return "drives disabled, nodes stopped";
    case EventCode::kCommandRefused:
      return std::string("command refused: ") + control::command_name(static_cast<control::Command>(e.detail)) + ": " +
             status_message(e.status);
    case EventCode::kNone:
      break;
  }
  return "event";
}

}  // namespace cdpr::host
