// libFuzzer target: arbitrary bytes become a stream of CAN frames fed to every CANopen decoder and
// to a DriveMaster in each of its states. Nothing may crash, hang or trip the sanitizers; every
// decoded value re-encodes to the same identifier.
#include <cstddef>
#include <cstdint>
#include <cstring>

#include "cdpr/bus/canopen.hpp"
#include "cdpr/bus/drive_master.hpp"

using namespace cdpr::bus;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static DriveMaster master;
  static bool ready = false;
  if (!ready) {
    MasterConfig c;
    c.drives = 2;
    c.drive[0].winch.params.node_id = 1;
    c.drive[1].winch.params.node_id = 2;
    master.init(c);
    ready = true;
  }
  CanFrame frames[16];
  int count = 0;
  std::size_t at = 0;
  while (at + 3 <= size && count < 16) {
    CanFrame& f = frames[count++];
    f.can_id = (static_cast<std::uint32_t>(data[at]) << 8 | data[at + 1]) & 0x7FF;
    if (data[at] & 0x80) f.can_id |= kCanErrFlag;
    if (data[at] & 0x40) f.can_id |= kCanRtrFlag;
    f.len = data[at + 2] % 9;
    at += 3;
    for (int i = 0; i < f.len && at < size; ++i) f.data[i] = data[at++];
    std::uint8_t node;
    NmtState st;
    NmtCommand cmd;
    Emergency e;
    SdoRequest q;
    SdoResponse r;
    if (decode_heartbeat(f, node, st) && heartbeat_frame(node, st).can_id != f.can_id) __builtin_trap();
    if (decode_nmt(f, cmd, node) && nmt_frame(cmd, node).data[0] != f.data[0]) __builtin_trap();
    if (decode_emcy(f, node, e) && emcy_frame(node, e).can_id != f.can_id) __builtin_trap();
    if (decode_sdo_request(f, node, q) && sdo_request_frame(node, q).can_id != f.can_id) __builtin_trap();
    if (decode_sdo_response(f, node, r) && sdo_response_frame(node, r).can_id != f.can_id) __builtin_trap();
    PdoMapping m;
    m.count = 2;
    m.entries[0] = {0x6041, 0, 16};
    m.entries[1] = {0x6064, 0, 32};
    std::uint32_t v[2];
    decode_pdo(f, m, v);
  }
  // The master takes whatever arrives, in whatever state the previous inputs left it.
  static std::uint64_t now = 1;
  now += 1000 + (size % 7) * 300;
  FrameBuffer tx;
  if (size > 0 && data[0] == 0x55) master.start();
  if (size > 1 && data[1] == 0xAA) master.reset_fault();
  master.process(now, frames, count, tx);
  if (tx.count > kMaxFramesPerCycle) __builtin_trap();
  return 0;
}
