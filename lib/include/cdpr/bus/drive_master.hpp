// The cyclic CANopen master of the winch drives (CiA 402, cyclic synchronous position mode).
// CANopenNode style: init(config), then process(now, received frames) → frames to send, every
// cycle; time comes in, nothing reads a clock, no heap, bounded work per call. The master composes
// parts that each have their own process(now): the drives' configuration by SDO
// (sdo_configurator.hpp, the list in master_config.hpp), its heartbeat producer and one consumer per
// drive, the SYNC producer (heartbeat.hpp) and one CiA 402 drive each (cia402_drive.hpp), over the
// state, fault and frames they share (master_context.hpp).
//
// Bring-up: NMT reset communication, wait for every boot-up; per drive by expedited SDO: mode 8
// (CSP), interpolation period 0x60C2 = the SYNC period, RPDO1 = target position (0x607A, on SYNC),
// RPDO2 = controlword (0x6040, on change), TPDO1 = statusword + position actual (on every SYNC),
// heartbeat producer, heartbeat consumer of the master (0x1016) with "fault" on its loss (0x6007);
// NMT start; SYNC starts; each target is set to the drive's actual position before the enable
// sequence (no jump on enable), then shutdown → switch on → enable operation. Then CSP targets every
// SYNC, statusword and position read back. The master produces its own heartbeat from the start, so
// the drives stop (fault, with their quick-stop reaction) when the controller dies.
// Supervision: an EMCY, a statusword fault, a heartbeat timeout, an unexpected boot-up, a
// following error or missed TPDOs quick-stop every drive in the same cycle and latch a fault naming
// the drive and the cause, until reset_fault(); quick_stop() does the same on the controller's word.
// Speed and acceleration limits are the controller's (control/setpoint_supervisor.hpp): the master
// converts lengths to counts.
#pragma once

#include <cstdint>

#include "cdpr/bus/can_frame.hpp"
#include "cdpr/bus/canopen.hpp"
#include "cdpr/bus/cia402.hpp"
#include "cdpr/bus/cia402_drive.hpp"
#include "cdpr/bus/heartbeat.hpp"
#include "cdpr/bus/master_config.hpp"
#include "cdpr/bus/master_context.hpp"
#include "cdpr/bus/sdo_configurator.hpp"
#include "cdpr/bus/winch_map.hpp"
#include "cdpr/status.hpp"

namespace cdpr::bus {

class DriveMaster {
 public:
  Status init(const MasterConfig& config);
  // Starts the bring-up at the next process() call.
  Status start();
  // One cycle. `now_us` is monotonic; `rx` the frames received since the last call.
  Status process(std::uint64_t now_us, const CanFrame* rx, int rx_count, FrameBuffer& tx);
  // CSP targets (cable lengths, m) for the next SYNC: kWrongState while not operational, kNotFinite
  // or kOutOfRange for a length the counts cannot hold (the drives keep the previous targets).
  Status set_target_lengths(const double* lengths, int count);
  // Quick stop of every drive in the next process() call, latched as kControllerStop with `detail`.
  Status quick_stop(std::uint32_t detail);
  // Clears a latched fault: faulted drives get a fault reset, then the enable sequence runs again
  // with targets at the actual positions. After a drive has booted again since its configuration
  // (a brown-out: its objects are at their factory values, its reactions 0x605A/0x605E/0x6085
  // among them), the reset is a whole bring-up instead: NMT reset communication, every drive's
  // SDO configuration written again, NMT start, then the enable sequence.
  Status reset_fault();
  // A drive booted again since the last configuration: the next reset re-configures every drive.
  bool needs_reconfiguration() const { return reconfigure_; }
  // Disables every drive (controlword 0) and stops the nodes.
  Status shutdown();

  MasterState state() const { return master_.state(); }
  const Fault& fault() const { return master_.fault(); }
  const DriveStatus& drive(int i) const { return drives_[i].status(); }
  // The last heartbeat heard from drive i (µs), and whether it booted in this bring-up.
  const HeartbeatConsumer& heartbeat(int i) const { return consumers_[i]; }
  // Drive i's bring-up writes (valid once the master has left kBooting).
  const SdoConfigurator& configuration(int i) const { return sdo_[i]; }
  double actual_length(int i) const { return drives_[i].winch().to_length(drives_[i].status().actual_counts); }
  const MasterCounters& counters() const { return master_.counters(); }

 private:
  void handle(const CanFrame& f, std::uint64_t now);
  void handle_heartbeat(int i, NmtState nmt, std::uint64_t now);
  void handle_tpdo(const CanFrame& f, bool on_sync);
  void handle_sdo(std::uint8_t node, const SdoResponse& r);
  int drive_of(std::uint8_t node) const;
  void begin_bring_up(std::uint64_t now);
  void process_booting(std::uint64_t now);
  void process_configuring(std::uint64_t now);
  void process_sync(std::uint64_t now);
  void process_enabling(std::uint64_t now);
  void process_operational();
  void process_reset(std::uint64_t now);
  bool any_fault_reaction() const;  // a drive still slowing down on its own after a fault
  void send_targets();

  MasterConfig config_;
  MasterContext master_;
  HeartbeatProducer heartbeat_;
  SyncProducer sync_;
  HeartbeatConsumer consumers_[kMaxDrives];
  SdoConfigurator sdo_[kMaxDrives];
  Cia402Drive drives_[kMaxDrives];
  PdoMapping tpdo1_, tpdo2_;  // the drives' TPDOs as configured (decoded with decode_pdo)
  bool started_ = false;
  bool pending_reset_ = false;
  bool reconfigure_ = false;  // a boot-up was heard after the configuration began
  bool pending_shutdown_ = false;
};

}  // namespace cdpr::bus
