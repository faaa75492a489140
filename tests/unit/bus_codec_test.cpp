// Golden CANopen frames (bytes worked out by hand from CiA 301 / CiA 402), statusword decoding,
// the winch map, the bus-load calculator, and malformed frames refused by every decoder.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

#include "cdpr/bus/bus_load.hpp"
#include "cdpr/bus/canopen.hpp"
#include "cdpr/bus/cia402.hpp"
#include "cdpr/bus/winch_map.hpp"

namespace cdpr::bus {
namespace {

void expect_frame(const CanFrame& f, std::uint32_t id, std::vector<int> bytes) {
  EXPECT_EQ(f.can_id, id);
  ASSERT_EQ(f.len, bytes.size());
  for (size_t i = 0; i < bytes.size(); ++i) EXPECT_EQ(f.data[i], bytes[i]) << "byte " << i;
}

TEST(CanOpenGolden, Nmt) {
  expect_frame(nmt_frame(NmtCommand::kStart, 0), 0x000, {0x01, 0x00});
  expect_frame(nmt_frame(NmtCommand::kResetCommunication, 5), 0x000, {0x82, 0x05});
  expect_frame(nmt_frame(NmtCommand::kStop, 127), 0x000, {0x02, 0x7F});
  NmtCommand c;
  std::uint8_t node;
  ASSERT_TRUE(decode_nmt(nmt_frame(NmtCommand::kPreOperational, 9), c, node));
  EXPECT_EQ(c, NmtCommand::kPreOperational);
  EXPECT_EQ(node, 9);
}

TEST(CanOpenGolden, SyncHeartbeatEmcy) {
  expect_frame(sync_frame(), 0x080, {});
  expect_frame(sync_frame(7), 0x080, {0x07});
  expect_frame(heartbeat_frame(3, NmtState::kOperational), 0x703, {0x05});
  expect_frame(heartbeat_frame(3, NmtState::kBootUp), 0x703, {0x00});
  expect_frame(heartbeat_frame(12, NmtState::kPreOperational), 0x70C, {0x7F});
  Emergency e;
  e.error_code = 0x8611;  // following error (CiA 402)
  e.error_register = 0x01;
  expect_frame(emcy_frame(2, e), 0x082, {0x11, 0x86, 0x01, 0, 0, 0, 0, 0});
  std::uint8_t node;
  Emergency back;
  ASSERT_TRUE(decode_emcy(emcy_frame(2, e), node, back));
  EXPECT_EQ(node, 2);
  EXPECT_EQ(back.error_code, 0x8611);
}

TEST(CanOpenGolden, ExpeditedSdo) {
  SdoRequest r{true, 0x6060, 0x00, 8, 1};
  expect_frame(sdo_request_frame(1, r), 0x601, {0x2F, 0x60, 0x60, 0x00, 0x08, 0, 0, 0});
  r = SdoRequest{true, 0x1600, 0x01, 0x607A0020, 4};
  expect_frame(sdo_request_frame(1, r), 0x601, {0x23, 0x00, 0x16, 0x01, 0x20, 0x00, 0x7A, 0x60});
  r = SdoRequest{true, 0x1017, 0x00, 50, 2};
  expect_frame(sdo_request_frame(4, r), 0x604, {0x2B, 0x17, 0x10, 0x00, 0x32, 0x00, 0, 0});
  r = SdoRequest{false, 0x6041, 0x00, 0, 4};
  expect_frame(sdo_request_frame(1, r), 0x601, {0x40, 0x41, 0x60, 0x00, 0, 0, 0, 0});
  SdoResponse ack;
  ack.write = true;
  ack.index = 0x6060;
  expect_frame(sdo_response_frame(1, ack), 0x581, {0x60, 0x60, 0x60, 0x00, 0, 0, 0, 0});
  SdoResponse up;
  up.write = false;
  up.index = 0x6041;
  up.value = 0x0027;
  up.size = 2;
  expect_frame(sdo_response_frame(1, up), 0x581, {0x4B, 0x41, 0x60, 0x00, 0x27, 0x00, 0, 0});
  SdoResponse abort;
  abort.abort = true;
  abort.index = 0x2000;
  abort.subindex = 3;
  abort.value = kSdoAbortNoObject;
  expect_frame(sdo_response_frame(1, abort), 0x581, {0x80, 0x00, 0x20, 0x03, 0x00, 0x00, 0x02, 0x06});
  // Round trips.
  std::uint8_t node;
  SdoRequest rb;
  ASSERT_TRUE(decode_sdo_request(sdo_request_frame(7, SdoRequest{true, 0x60C2, 2, 0xFC, 1}), node, rb));
  EXPECT_EQ(node, 7);
  EXPECT_EQ(rb.index, 0x60C2);
  EXPECT_EQ(rb.subindex, 2);
  EXPECT_EQ(rb.value, 0xFCu);
  EXPECT_EQ(rb.size, 1);
  SdoResponse sb;
  ASSERT_TRUE(decode_sdo_response(sdo_response_frame(1, abort), node, sb));
  EXPECT_TRUE(sb.abort);
  EXPECT_EQ(sb.value, kSdoAbortNoObject);
}

TEST(CanOpenGolden, PdoMapping) {
  PdoMapping tpdo;
  tpdo.count = 2;
  tpdo.entries[0] = {0x6041, 0, 16};
  tpdo.entries[1] = {0x6064, 0, 32};
  EXPECT_EQ(tpdo.bytes(), 6);
  EXPECT_EQ(tpdo.mapping_word(1), 0x60640020u);
  const std::uint32_t values[2] = {0x0027, 0xFFFFFF9Cu};  // −100 counts
  CanFrame f;
  ASSERT_TRUE(encode_pdo(0x181, tpdo, values, f));
  expect_frame(f, 0x181, {0x27, 0x00, 0x9C, 0xFF, 0xFF, 0xFF});
  std::uint32_t back[2];
  ASSERT_TRUE(decode_pdo(f, tpdo, back));
  EXPECT_EQ(back[1], values[1]);
  // Two drives' targets packed in one frame by dummy mapping.
  PdoMapping packed;
  packed.count = 2;
  packed.entries[0] = {0x607A, 0, 32};
  packed.entries[1] = {0x0000, 0, 32};  // dummy: the other drive's half
  const std::uint32_t t[2] = {0x01020304, 0};
  ASSERT_TRUE(encode_pdo(0x201, packed, t, f));
  EXPECT_EQ(f.len, 8);
  f.len = 5;
  EXPECT_FALSE(decode_pdo(f, packed, back));  // wrong length
}

TEST(Cia402, EveryStatuswordStateDecodes) {
  const struct {
    std::uint16_t sw;
    DriveState state;
  } cases[] = {
      {0x0000, DriveState::kNotReadyToSwitchOn},
      {0x0040, DriveState::kSwitchOnDisabled},
      {0x0021, DriveState::kReadyToSwitchOn},
      {0x0023, DriveState::kSwitchedOn},
      {0x0027, DriveState::kOperationEnabled},
      {0x0007, DriveState::kQuickStopActive},
      {0x000F, DriveState::kFaultReactionActive},
      {0x0008, DriveState::kFault},
      // Manufacturer, warning, remote and target-reached bits do not change the state.
      {0x1637, DriveState::kOperationEnabled},
      {0x0250, DriveState::kSwitchOnDisabled},
      {0x0218, DriveState::kFault},
      {0x0231, DriveState::kReadyToSwitchOn},
  };
  for (const auto& c : cases) EXPECT_EQ(decode_statusword(c.sw), c.state) << std::hex << c.sw;
  for (DriveState s : {DriveState::kSwitchOnDisabled, DriveState::kReadyToSwitchOn, DriveState::kSwitchedOn,
                       DriveState::kOperationEnabled, DriveState::kQuickStopActive, DriveState::kFault})
    EXPECT_EQ(decode_statusword(statusword_of(s)), s);
}

TEST(Cia402, ControlwordSequenceEnablesAndQuickStops) {
  DriveState s = DriveState::kSwitchOnDisabled;
  for (int k = 0; k < 5 && s != DriveState::kOperationEnabled; ++k)
    s = apply_controlword(s, controlword_towards_enabled(s));
  EXPECT_EQ(s, DriveState::kOperationEnabled);
  s = apply_controlword(s, controlword::kQuickStop);
  EXPECT_EQ(s, DriveState::kQuickStopActive);
  EXPECT_EQ(apply_controlword(s, controlword::kEnableOperation), DriveState::kQuickStopActive);
  EXPECT_EQ(apply_controlword(s, controlword::kDisableVoltage), DriveState::kSwitchOnDisabled);
  EXPECT_EQ(apply_controlword(DriveState::kFault, controlword::kEnableOperation), DriveState::kFault);
  EXPECT_EQ(apply_controlword(DriveState::kFault, controlword::kFaultReset), DriveState::kSwitchOnDisabled);
}

TEST(WinchMap, LengthCountsRoundTripAndLimits) {
  WinchMap w;
  w.params.drum_radius = 0.02;
  w.params.gear_ratio = 5.0;
  w.params.counts_per_rev = 4096;
  w.params.sign = -1;
  w.params.length_offset = 0.3;
  std::int32_t c;
  ASSERT_EQ(w.to_counts(0.3 + 2 * kPi * 0.02, c), Status::kOk);  // one drum turn
  EXPECT_EQ(c, -5 * 4096);
  EXPECT_NEAR(w.to_length(c), 0.3 + 2 * kPi * 0.02, 1e-12);
  EXPECT_EQ(w.to_counts(std::nan(""), c), Status::kNotFinite);
  EXPECT_EQ(w.to_counts(1e9, c), Status::kOutOfRange);
  double rate, accel;
  w.limits.max_speed = 0.5;
  w.limits.max_accel = 5.0;
  EXPECT_EQ(w.limits.check_step(0.4, 1.0, 1.0004, 1e-3, rate, accel), Status::kOk);  // 0.4 m/s, no acceleration
  EXPECT_NEAR(rate, 0.4, 1e-9);
  EXPECT_NEAR(accel, 0.0, 1e-6);
  EXPECT_EQ(w.limits.check_step(0.6, 1.0, 1.0006, 1e-3, rate, accel), Status::kSpeedLimit);      // 0.6 m/s
  EXPECT_EQ(w.limits.check_step(0.4, 1.0, 1.0, 1e-3, rate, accel), Status::kAccelerationLimit);  // 400 m/s²
  EXPECT_NEAR(accel, -400.0, 1e-6);
  EXPECT_EQ(w.limits.check_step(0.0, 1.0, 1.0 + 4.999e-6, 1e-3, rate, accel), Status::kOk);  // 4.999 m/s²
  EXPECT_EQ(w.limits.check_step(0.0, 1.0, 1.0 + 5.01e-6, 1e-3, rate, accel), Status::kAccelerationLimit);
  EXPECT_EQ(w.limits.check_step(0.0, 1.0, std::nan(""), 1e-3, rate, accel), Status::kNotFinite);
  EXPECT_EQ(w.limits.check_step(0.0, 1.0, 1.0, 0.0, rate, accel), Status::kInvalidArgument);
}

TEST(BusLoad, FourDrivesAtOneKilohertz) {
  EXPECT_EQ(worst_case_frame_bits(0), 55);
  EXPECT_EQ(worst_case_frame_bits(4), 95);
  EXPECT_EQ(worst_case_frame_bits(8), 135);
  BusConfig c;
  c.drives = 4;
  c.sync_rate_hz = 1000;
  c.heartbeat_hz = 0;
  c.master_heartbeat_hz = 0;
  BusLoad load;
  EXPECT_EQ(check_bus_load(c, load), Status::kBusOverload);
  EXPECT_NEAR(load.load, 0.895, 1e-9);  // "about 90 %"
  EXPECT_LT(load.max_rate_hz, 1000);
  EXPECT_NEAR(load.max_rate_hz, 0.7e6 / 895, 1e-6);
  c.packed = true;
  const BusLoad packed = bus_load(c, 0.7);
  EXPECT_NEAR(packed.load, (55 + 2 * 135 + 4 * 95) / 1000.0, 1e-9);
  c.sync_rate_hz = 500;
  c.packed = false;
  EXPECT_EQ(check_bus_load(c, load), Status::kOk);
  EXPECT_NEAR(load.load, 0.4475, 1e-9);
  // The master's own heartbeat (one 1-byte frame per period) is on the bus too.
  c.master_heartbeat_hz = 20;
  EXPECT_NEAR(bus_load(c, 0.7).load - load.load, 20.0 * worst_case_frame_bits(1) / 1e6, 1e-12);
  std::printf("bus load, 4 drives, 1 Mbit/s: 1 kHz plain %.1f%%, packed %.1f%%; 500 Hz plain %.1f%%, packed %.1f%%\n",
              100 * bus_load(BusConfig{4, 1000, 1e6, false, 0}, 0.7).load,
              100 * bus_load(BusConfig{4, 1000, 1e6, true, 0}, 0.7).load,
              100 * bus_load(BusConfig{4, 500, 1e6, false, 0}, 0.7).load,
              100 * bus_load(BusConfig{4, 500, 1e6, true, 0}, 0.7).load);
}

// Random frames: decoders either refuse them or give a value that re-encodes to the same frame.
TEST(CanOpenDecoders, RandomFramesNeverCrashAndRoundTrip) {
  std::mt19937 rng(5);
  for (int k = 0; k < 200000; ++k) {
    CanFrame f;
    f.can_id = rng() & 0x7FF;
    if (k % 97 == 0) f.can_id |= kCanErrFlag;
    f.len = static_cast<std::uint8_t>(rng() % 9);
    for (auto& b : f.data) b = static_cast<std::uint8_t>(rng());
    std::uint8_t node;
    NmtState st;
    if (decode_heartbeat(f, node, st)) EXPECT_EQ(heartbeat_frame(node, st).data[0], f.data[0] & 0x7F);
    NmtCommand c;
    if (decode_nmt(f, c, node)) EXPECT_EQ(nmt_frame(c, node).data[0], f.data[0]);
    Emergency e;
    if (decode_emcy(f, node, e)) EXPECT_EQ(emcy_frame(node, e).can_id, f.can_id);
    SdoResponse r;
    if (decode_sdo_response(f, node, r)) EXPECT_EQ(sdo_response_frame(node, r).can_id, f.can_id);
    SdoRequest q;
    if (decode_sdo_request(f, node, q)) EXPECT_EQ(sdo_request_frame(node, q).can_id, f.can_id);
  }
}

}  // namespace
}  // namespace cdpr::bus
