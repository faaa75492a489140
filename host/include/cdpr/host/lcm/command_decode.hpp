// A COMMAND datagram decoded and its numbers held to their bounds, before anything is planned: the
// one decoding of the listener and of the LCM fuzzer (no state, no planning, no heap beyond LCM's).
#pragma once

#include <string>

#include "cdpr/command_t.hpp"
#include "cdpr/host/control/move_defaults.hpp"
#include "cdpr/host/error.hpp"
#include "cdpr/motion/planner.hpp"

namespace cdpr::host {

// A COMMAND message's bytes → the command, and for a goal its request (the defaults with the message's
// law, shaper, T, alpha). kInvalidArgument / kNotFinite, naming the field, for a malformed message, an unknown
// command, law or shaper, a goal that is not finite. No planning (and no state): the listener does
// that next; the LCM fuzzer calls this alone.
Error decode_command(const void* data, int size, int cables, const MoveDefaults& defaults, cdpr::command_t& cmd,
                     MoveRequest& req);

}  // namespace cdpr::host
