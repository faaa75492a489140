// Words for what the controller reports: one line per event, with cable names, the fault's cause and
// CANopen codes decoded (EMCY error codes of CiA 301/402, SDO abort codes). Host only: the firmware
// reports plain records.
#pragma once

#include <cstdint>
#include <string>

#include "cdpr/control/event.hpp"
#include "cdpr/model/robot.hpp"

namespace cdpr::host {

std::string describe(const control::Event& event, const Robot& robot);
// "0x8130 heartbeat or life guard error" (the class of the code when it is not in the table).
std::string emcy_text(std::uint16_t code);
// "0x06020000 object does not exist in the object dictionary".
std::string sdo_abort_text(std::uint32_t code);

}  // namespace cdpr::host
