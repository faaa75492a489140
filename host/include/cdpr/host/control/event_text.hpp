// Words for what the controller reports: one line per event, with cable names, the fault's cause and
// CANopen codes decoded (EMCY error codes of CiA 301/402, SDO abort codes). Host only: the firmware
// reports plain records.
#pragma once

#include <cstdint>
#include <string>

#include "cdpr/control/event.hpp"
#include "cdpr/control/move_check.hpp"
#include "cdpr/model/robot.hpp"

namespace cdpr::host {

std::string describe(const control::Event& event, const Robot& robot);
// Why check_move refused a move, in words: "cable 4 would drop to -12.31 N at t = 2.500 s", "cable 1
// would accelerate at 0.124 m/s^2 at t = 0.002 s, over the winch limit of 0.010 m/s^2"; "" when
// accepted. `speed_option`/`accel_option` name the settings a user would change (may be "").
std::string refusal_text(const Robot& robot, const control::MoveReport& report, const char* speed_option = "",
                         const char* accel_option = "");
// "0x8130 heartbeat or life guard error" (the class of the code when it is not in the table).
std::string emcy_text(std::uint16_t code);
// "0x06020000 object does not exist in the object dictionary".
std::string sdo_abort_text(std::uint32_t code);

}  // namespace cdpr::host
