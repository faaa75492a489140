// The simulated drives' torque sensing (issue 21): 0x6077, in per mille of 0x6076, is the motor
// torque that holds the plant's cable tension through the drum and the gear, plus the winch's
// friction when it turns, with a current loop's noise, rounded as a drive reports it. Checked on
// Section VI through the whole simulation (controller, CSP drives, elastic plant): at rest it is the
// tension's image exactly; moving, the friction shows with the motion's sign; the noise has the
// rms it was given; and a master maps it into a TPDO and reads what the drive holds.
#include <gtest/gtest.h>

#include "cdpr/bus/sdo_configurator.hpp"

#include <cmath>
#include <cstdio>

#include "cdpr/bus/bus_load.hpp"
#include "cdpr/control/move_check.hpp"
#include "cdpr/dynamics/equilibrium_analysis.hpp"
#include "cdpr/host/sim/simulation.hpp"
#include "cdpr/host/sim/virtual_drive_objects.hpp"
#include "cdpr/motion/planner.hpp"
#include "test_support.hpp"

namespace cdpr {
namespace {

const Vec6<double> kFrom = test::pose(0.36, -0.82, -0.37, -0.35, 0.51, 0.12);
const Vec6<double> kTo = test::pose(1.82, 0.55, -0.37, 0.38, -0.25, 0.0);

struct TorqueRig {
  Robot robot = test::load_robot("unibo-4cable");
  host::Simulation sim;
  Vec6<double> start_pose;
  explicit TorqueRig(const host::DriveTorqueSettings& torque, bool mapped = false) {
    host::SimulationConfig sc;
    sc.controller = control::make_controller_config(robot, 1000.0, bus::WinchLimits{2.0, 10.0});
    sc.controller.master.torque = mapped;  // the master maps 0x6077 into TPDO1
    sc.plant.drives = torque;
    EquilibriumAnalysis start;
    EXPECT_EQ(analyse_at_controlled(robot, test::controlled(4), kFrom, {}, start), Status::kOk);
    start_pose = start.pose;
    EXPECT_FALSE(sim.init(robot, sc, start.pose, start.lengths));
    for (int k = 0; k < 3000 && sim.controller().state() != control::ControllerState::kHolding; ++k) sim.process();
    EXPECT_EQ(sim.controller().state(), control::ControllerState::kHolding);
  }
  // The per mille the tension alone gives (r / gear at the motor).
  double ideal(int i, const host::DriveTorqueSettings& t) {
    const WinchParams& w = robot.cables[i].winch;
    return 1000.0 * sim.plant().tensions()[i] * w.drum_radius / w.gear_ratio / t.rated_torque;
  }
  bool start_move() {
    MoveRequest r;
    r.from = start_pose;
    r.to = kTo;
    r.controlled = test::controlled(4);
    r.kind = LawKind::kShaped;
    Plan plan;
    PlanReport report;
    if (plan_move(robot, r, plan, report) != Status::kOk) return false;
    plan.min_tension = -1e9;
    control::CheckedMove move;
    return control::check_move(robot, sim.controller().limits(), plan, move) == Status::kOk &&
           sim.controller().submit(move) == Status::kOk;
  }
};

TEST(DriveTorque, AtRestTheDrivesReportTheTensionsTheyHold) {
  host::DriveTorqueSettings t;
  t.torque_noise = 0.0;
  TorqueRig rig(t);
  for (int k = 0; k < 500; ++k) rig.sim.process();  // settled on its elastic cables
  for (int i = 0; i < 4; ++i) {
    const host::VirtualDrive& d = rig.sim.drives().drive(i);
    EXPECT_GT(rig.sim.plant().tensions()[i], 5.0) << "cable " << i + 1;
    EXPECT_NEAR(d.torque_actual(), rig.ideal(i, t), 0.5 + 1000.0 * t.coulomb_friction / t.rated_torque)
        << "cable " << i + 1 << ": at rest, the tension's image (within the per mille and the static friction)";
    std::printf("cable %d: tension %.2f N -> 0x6077 %d per mille (ideal %.2f)\n", i + 1, rig.sim.plant().tensions()[i],
                d.torque_actual(), rig.ideal(i, t));
  }
}

TEST(DriveTorque, MovingTheFrictionShowsWithTheMotionsSign) {
  host::DriveTorqueSettings t;
  t.torque_noise = 0.0;
  t.coulomb_friction = 0.1;
  t.viscous_friction = 0.0;
  TorqueRig rig(t);
  ASSERT_TRUE(rig.start_move());
  int winding_in = 0, paying_out = 0;
  for (int k = 0; k < 2000; ++k) {
    ASSERT_EQ(rig.sim.process(), Status::kOk);
    for (int i = 0; i < 4; ++i) {
      const host::VirtualDrive& d = rig.sim.drives().drive(i);
      const double v = d.speed_counts_per_s();
      if (std::fabs(v) < 50.0) continue;
      // The winch's sign is +1: counts fall as the cable winds in, and friction adds to the holding.
      const double friction = d.motor_torque() - d.sensed_tension() * 0.02;
      if (v < 0) {
        EXPECT_NEAR(friction, t.coulomb_friction, 1e-9) << "cable " << i + 1;
        ++winding_in;
      } else {
        EXPECT_NEAR(friction, -t.coulomb_friction, 1e-9) << "cable " << i + 1;
        ++paying_out;
      }
    }
  }
  EXPECT_GT(winding_in, 100);
  EXPECT_GT(paying_out, 100);
}

TEST(DriveTorque, TheNoiseHasItsRmsAndTheValuesArePerMille) {
  host::DriveTorqueSettings t;
  t.torque_noise = 3.0;
  t.coulomb_friction = 0.0;
  TorqueRig rig(t);
  for (int k = 0; k < 300; ++k) rig.sim.process();
  double sum = 0.0, sum2 = 0.0;
  const int samples = 4000;
  for (int k = 0; k < samples; ++k) {
    rig.sim.process();
    const double e = rig.sim.drives().drive(0).torque_actual() - rig.ideal(0, t);
    sum += e;
    sum2 += e * e;
  }
  const double mean = sum / samples, rms = std::sqrt(sum2 / samples - mean * mean);
  // Gaussian noise of 3 per mille and the rounding's 1/sqrt(12): sqrt(9 + 1/12) = 3.01.
  EXPECT_NEAR(rms, 3.01, 0.3);
  EXPECT_NEAR(mean, 0.0, 0.5);
}

// Asked to, the master maps 0x6077 into each drive's TPDO1 at bring-up and reads what the drive
// reports every SYNC; the bus load counts the 2 bytes (20 bits a drive and cycle, worst-case stuffing).
TEST(DriveTorque, TheMasterMapsItAndReadsIt) {
  host::DriveTorqueSettings t;
  t.torque_noise = 0.0;
  TorqueRig rig(t, true);
  for (int k = 0; k < 500; ++k) rig.sim.process();
  for (int i = 0; i < 4; ++i) {
    const bus::DriveStatus& seen = rig.sim.controller().master().drive(i);
    EXPECT_EQ(seen.torque_permille, rig.sim.drives().drive(i).torque_actual()) << "cable " << i + 1;
    EXPECT_GT(seen.torque_permille, 50) << "cable " << i + 1;
  }
  TorqueRig unmapped(t, false);
  for (int k = 0; k < 100; ++k) unmapped.sim.process();
  EXPECT_EQ(unmapped.sim.controller().master().drive(0).torque_permille, 0) << "not mapped, not read";
  bus::BusConfig plain{4, 1000.0, 1e6, false, 10.0, 20.0, false}, with = plain;
  with.torque = true;
  EXPECT_EQ(bus::bus_load(with, 0.7).bits_per_cycle - bus::bus_load(plain, 0.7).bits_per_cycle, 4 * 20);
  plain.packed = with.packed = true;
  EXPECT_EQ(bus::bus_load(with, 0.7).bits_per_cycle - bus::bus_load(plain, 0.7).bits_per_cycle, 4 * 20);
}

// What the per mille is of: with the torque mapped the master reads each drive's 0x6076 once at
// bring-up (mN·m) and keeps it, so the torque can be read as a tension (the calibration does).
TEST(DriveTorque, TheMasterReadsTheRatedTorqueItIsRelativeTo) {
  host::DriveTorqueSettings t;
  t.rated_torque = 3.5;
  TorqueRig rig(t, true);
  for (int i = 0; i < 4; ++i)
    EXPECT_EQ(rig.sim.controller().master().configuration(i).read_value(bus::object::kRatedTorque, 0), 3500u)
        << "cable " << i + 1;
  TorqueRig unmapped(t, false);
  EXPECT_EQ(unmapped.sim.controller().master().configuration(0).read_value(bus::object::kRatedTorque, 0), 0u)
      << "not mapped: not read";
}

// A drive without 0x6076 (a vendor's, or one whose EDS lacks it) answers the upload with an abort:
// the value is unknown (0) and the bring-up goes on; an abort of a write is still the drive's fault.
TEST(DriveTorque, ADriveWithoutTheRatedTorqueIsNoFault) {
  bus::SdoConfigurator c;
  c.clear(5);
  ASSERT_TRUE(c.add(0x6060, 0, 8, 1));
  ASSERT_TRUE(c.add_read(bus::object::kRatedTorque, 0));
  bus::MasterContext m;
  bus::FrameBuffer tx;
  m.begin_cycle(1000, &tx);
  m.enter(bus::MasterState::kConfiguring);
  EXPECT_EQ(c.process(1000, 500000, 0, m), bus::SdoConfigurator::Progress::kBusy);  // the write
  bus::SdoResponse ok;
  ok.index = 0x6060;
  EXPECT_TRUE(c.on_response(ok, 0, m));
  EXPECT_EQ(c.process(2000, 500000, 0, m), bus::SdoConfigurator::Progress::kBusy);  // the upload
  std::uint8_t node = 0;
  bus::SdoRequest sent;
  ASSERT_TRUE(bus::decode_sdo_request(tx.frames[tx.count - 1], node, sent));
  EXPECT_FALSE(sent.write);
  EXPECT_EQ(sent.index, bus::object::kRatedTorque);
  bus::SdoResponse abort;
  abort.abort = true;
  abort.write = false;
  abort.index = bus::object::kRatedTorque;
  abort.value = bus::kSdoAbortNoObject;
  EXPECT_TRUE(c.on_response(abort, 0, m));
  EXPECT_TRUE(c.done());
  EXPECT_EQ(m.state(), bus::MasterState::kConfiguring) << "no fault";
  EXPECT_EQ(c.read_value(bus::object::kRatedTorque, 0), 0u);
  // A write aborted is the drive's fault, as before.
  bus::SdoConfigurator w;
  w.clear(5);
  ASSERT_TRUE(w.add(0x6060, 0, 8, 1));
  (void)w.process(3000, 500000, 0, m);
  bus::SdoResponse refused = abort;
  refused.write = true;
  refused.index = 0x6060;
  EXPECT_TRUE(w.on_response(refused, 0, m));
  EXPECT_EQ(m.fault().cause, bus::FaultCause::kSdoAbort);
}

TEST(DriveTorque, TheObjectsAreInTheDictionary) {
  const host::OdSubEntry* rated = host::virtual_drive_entry(0x6076, 0);
  const host::OdSubEntry* actual = host::virtual_drive_entry(0x6077, 0);
  ASSERT_NE(rated, nullptr);
  ASSERT_NE(actual, nullptr);
  EXPECT_EQ(actual->type, host::OdType::kInteger16);
  EXPECT_TRUE(actual->pdo_mappable);
  EXPECT_EQ(actual->access, host::OdAccess::kRo);
}

}  // namespace
}  // namespace cdpr
