// Who may command a controller, and what each may do: the operators file (--operators FILE), a YAML
// list read again on SIGHUP (a key taken out of it, or whose file is gone, is revoked at once).
//
//   # operators of this controller (reloaded on SIGHUP: systemctl reload cdpr-winch-controller)
//   - key: alice.key                      # an operator key file (cdpr keygen), relative to this file
//     may: [move, reset, shutdown, enable]
//   - key: bob.key
//     may: []                             # stop and quick stop only
//
// STOP and QUICK_STOP are always allowed to every key the controller knows: a stop is never refused
// for want of a permission. The file is read as a key is (regular, at most 64 KiB, owned by this
// user or root, nobody else may write it); an unknown key, permission or a duplicate key is refused
// naming it.
#pragma once

#include <string>
#include <vector>

#include "cdpr/host/auth/command_auth.hpp"
#include "cdpr/host/error.hpp"

namespace cdpr::host::auth {

// The permission a command needs (0 for STOP and QUICK_STOP: none), a command_t code.
unsigned permission_for(std::int8_t command);
const char* permission_name(unsigned permission);  // "move", "reset", ...
// "move, reset" for a set of permissions ("stop only" for none).
std::string permissions_text(unsigned may);

Result<std::vector<Key>> load_operators(const std::string& path);

}  // namespace cdpr::host::auth
