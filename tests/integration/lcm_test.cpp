// LCM in process (memq://): the simulation's telemetry on every channel at its rate, commands
// accepted and refused (each refusal with an event, and nothing moves), the types' fingerprints
// pinned, and no heap in the control thread with LCM on.
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <map>
#include <memory>
#include <mutex>
#include <new>
#include <string>
#include <thread>
#include <vector>

#include "cdpr/bus_t.hpp"
#include "cdpr/command_t.hpp"
#include "cdpr/drives_t.hpp"
#include "cdpr/event_t.hpp"
#include "cdpr/modal_t.hpp"
#include "cdpr/nonce_t.hpp"
#include "cdpr/plan_t.hpp"
#include "cdpr/plant_t.hpp"
#include "cdpr/setpoint_t.hpp"
#include "cdpr/host/lcm/command_listener.hpp"
#include "cdpr/host/lcm/lcm_observer.hpp"
#include "cdpr/host/lcm/telemetry.hpp"
#include "cdpr/host/sim/simulation.hpp"
#include "test_support.hpp"

// Allocations counted on the thread that asks (the control thread), not on the publisher's.
namespace {
thread_local bool t_counting = false;
thread_local long t_allocations = 0;
}  // namespace
void* operator new(std::size_t size) {
  if (t_counting) ++t_allocations;
  if (void* p = std::malloc(size ? size : 1)) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t size) {
  return operator new(size);
}
void operator delete(void* p) noexcept {
  std::free(p);
}
void operator delete[](void* p) noexcept {
  std::free(p);
}
void operator delete(void* p, std::size_t) noexcept {
  std::free(p);
}
void operator delete[](void* p, std::size_t) noexcept {
  std::free(p);
}

namespace cdpr {
namespace {

// The decoder's Error as the test reads it: its status, and its message in `why`.
Status status_of(const host::Error& e, std::string& why) {
  why = e.message;
  return e.status;
}

const Vec6<double> kStart = test::pose(0.36, -0.82, -0.37, -0.35, 0.51, 0.12);
const Vec6<double> kGoal = test::pose(1.82, 0.55, -0.37, 0.38, -0.25, 0.0);

// Every message on the prefix's channels, decoded where it matters.
struct Listener {
  std::mutex mutex;
  std::map<std::string, int> counts;
  std::map<std::string, std::int64_t> first, last;
  std::vector<cdpr::event_t> events;
  std::vector<cdpr::plan_t> plans;
  std::vector<cdpr::setpoint_t> setpoints;
  void on(const lcm::ReceiveBuffer* rbuf, const std::string& channel) {
    std::lock_guard<std::mutex> lock(mutex);
    ++counts[channel];
    std::int64_t utime = 0;
    const std::string kind = channel.substr(channel.rfind('_') + 1);  // CDPR_SIM_<KIND>
    if (kind == "EVENTS") {
      cdpr::event_t e;
      EXPECT_GT(e.decode(rbuf->data, 0, rbuf->data_size), 0);
      events.push_back(e);
      utime = e.utime;
    } else if (kind == "PLAN") {
      cdpr::plan_t p;
      EXPECT_GT(p.decode(rbuf->data, 0, rbuf->data_size), 0);
      plans.push_back(p);
      utime = p.utime;
    } else if (kind == "SETPOINT") {
      cdpr::setpoint_t s;
      EXPECT_GT(s.decode(rbuf->data, 0, rbuf->data_size), 0);
      setpoints.push_back(s);
      utime = s.utime;
    } else {
      // The others decode as their types (the fingerprint is checked by decode).
      cdpr::drives_t d;
      cdpr::plant_t p;
      cdpr::modal_t m;
      cdpr::bus_t b;
      if (kind == "DRIVES") {
        EXPECT_GT(d.decode(rbuf->data, 0, rbuf->data_size), 0);
        utime = d.utime;
      }
      if (kind == "PLANT") {
        EXPECT_GT(p.decode(rbuf->data, 0, rbuf->data_size), 0);
        utime = p.utime;
      }
      if (kind == "MODAL") {
        EXPECT_GT(m.decode(rbuf->data, 0, rbuf->data_size), 0);
        utime = m.utime;
        EXPECT_EQ(m.status, 0);
        EXPECT_TRUE(m.stable);
        EXPECT_GT(m.frequencies_hz[0], 0.9);  // Section VI's band: 1.1-2.3 Hz
        EXPECT_LT(m.frequencies_hz[1], 3.5);
      }
      if (kind == "BUS") {
        EXPECT_GT(b.decode(rbuf->data, 0, rbuf->data_size), 0);
        utime = b.utime;
      }
    }
    if (!first.count(channel)) first[channel] = utime;
    last[channel] = utime;
  }
  int count(const std::string& channel) {
    std::lock_guard<std::mutex> lock(mutex);
    return counts[channel];
  }
  bool refused_with(const std::string& words) {
    std::lock_guard<std::mutex> lock(mutex);
    for (const auto& e : events)
      if (e.code == 100 && e.text.find(words) != std::string::npos) return true;
    return false;
  }
};

// The simulation with telemetry and commands on one memq:// LCM, and a listener on the same.
struct MemqRig {
  Robot robot = test::load_robot("unibo-4cable");
  host::Simulation sim;
  host::Telemetry telemetry;
  host::CommandListener commands;
  std::unique_ptr<host::LcmObserver> observer;  // the simulation's samples to LCM
  Listener heard;
  std::thread handler;
  std::atomic<bool> running{true};

  void build(bool with_commands = true) {
    host::SimulationConfig sc;
    sc.controller = control::make_controller_config(robot, 1000.0, bus::WinchLimits{2.0, 10.0});
    EquilibriumAnalysis start;
    ASSERT_EQ(analyse_at_controlled(robot, test::controlled(4), kStart, AnalysisOptions{}, start), Status::kOk);
    const host::Error init = sim.init(robot, sc, start.pose, start.lengths);
    ASSERT_TRUE(init.is_ok()) << init.message;
    host::TelemetryConfig tc;
    tc.url = "memq://";
    tc.block_when_full = true;
    const host::Error started = telemetry.start(tc, robot);
    ASSERT_TRUE(started.is_ok()) << started.message;
    if (with_commands) {
      host::MoveDefaults defaults;
      host::CommandSecurity insecure;
      insecure.insecure = true;  // the simulation's default: these tests send unsigned commands
      commands.set_security(insecure);
      const host::Error listening = commands.start(telemetry, robot, sim.controller().limits(), defaults);
      ASSERT_TRUE(listening.is_ok()) << listening.message;
    }
    observer = std::make_unique<host::LcmObserver>(&telemetry, with_commands ? &commands : nullptr);
    sim.set_observer(observer.get());
    // memq delivers on the instance's own handle(), which the command listener runs when there is
    // one; a listener alone needs a handler thread of its own.
    telemetry.lcm()->subscribe(".*", &Listener::on, &heard);
    if (!with_commands)
      handler = std::thread([this] {
        while (running) telemetry.lcm()->handleTimeout(20);
      });
  }
  void run(double seconds) {
    const long cycles = static_cast<long>(std::lround(seconds / sim.period()));
    for (long k = 0; k < cycles; ++k) ASSERT_EQ(sim.process(), Status::kOk);
  }
  // Waits (wall clock) until `done` or a few seconds pass.
  template <class F>
  bool wait_for(F done) {
    for (int k = 0; k < 400; ++k) {
      if (done()) return true;
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    return done();
  }
  void send(const cdpr::command_t& c) { telemetry.lcm()->publish(telemetry.prefix() + "COMMAND", &c); }
  ~MemqRig() {
    running = false;
    if (handler.joinable()) handler.join();
    commands.stop();
    telemetry.stop();
  }
};

cdpr::command_t move_to(const Vec6<double>& goal) {
  cdpr::command_t c{};
  c.command = cdpr::command_t::MOVE;
  for (int k = 0; k < 6; ++k) c.goal[k] = goal[k];
  return c;
}

TEST(LcmTypes, FingerprintsArePinned) {
  // A changed field changes the fingerprint and old logs no longer decode: bump the type's VERSION
  // (and the readers), then pin the new hash here.
  struct Pin {
    const char* name;
    std::int64_t hash;
    int version;
  };
  const Pin pins[] = {
      {"setpoint_t", cdpr::setpoint_t::getHash(), cdpr::setpoint_t::VERSION},
      {"drives_t", cdpr::drives_t::getHash(), cdpr::drives_t::VERSION},
      {"plant_t", cdpr::plant_t::getHash(), cdpr::plant_t::VERSION},
      {"modal_t", cdpr::modal_t::getHash(), cdpr::modal_t::VERSION},
      {"plan_t", cdpr::plan_t::getHash(), cdpr::plan_t::VERSION},
      {"event_t", cdpr::event_t::getHash(), cdpr::event_t::VERSION},
      {"bus_t", cdpr::bus_t::getHash(), cdpr::bus_t::VERSION},
      {"command_t", cdpr::command_t::getHash(), cdpr::command_t::VERSION},
      {"nonce_t", cdpr::nonce_t::getHash(), cdpr::nonce_t::VERSION},
  };
  const std::map<std::string, std::pair<std::int64_t, int>> pinned = {
#include "lcm_fingerprints.inc"
  };
  for (const Pin& p : pins) {
    ASSERT_TRUE(pinned.count(p.name)) << p.name << " is not pinned";
    EXPECT_EQ(p.hash, pinned.at(p.name).first) << p.name << ": its fields changed; bump VERSION and re-pin";
    EXPECT_EQ(p.version, pinned.at(p.name).second) << p.name;
  }
}

TEST(LcmMemq, EveryChannelArrivesAtItsRate) {
  MemqRig rig;
  rig.build(false);
  rig.run(3.0);
  rig.telemetry.flush();
  ASSERT_TRUE(rig.wait_for([&] { return rig.heard.count("CDPR_SIM_BUS") >= 3; }));
  std::this_thread::sleep_for(std::chrono::milliseconds(200));
  // 3 s at 100 Hz, 10 Hz modal once holding, 1 Hz bus, events of the bring-up.
  EXPECT_NEAR(rig.heard.count("CDPR_SIM_SETPOINT"), 300, 2);
  EXPECT_NEAR(rig.heard.count("CDPR_SIM_DRIVES"), 300, 2);
  EXPECT_NEAR(rig.heard.count("CDPR_SIM_PLANT"), 300, 2);
  EXPECT_NEAR(rig.heard.count("CDPR_SIM_BUS"), 3, 1);
  EXPECT_GE(rig.heard.count("CDPR_SIM_EVENTS"), 4);  // the master's bring-up
  EXPECT_EQ(rig.telemetry.dropped(), 0u);
  const double span = (rig.heard.last["CDPR_SIM_SETPOINT"] - rig.heard.first["CDPR_SIM_SETPOINT"]) * 1e-6;
  EXPECT_NEAR((rig.heard.count("CDPR_SIM_SETPOINT") - 1) / span, 100.0, 1.0);
}

TEST(LcmMemq, AGoalOverLcmIsPlannedCheckedAndRun) {
  MemqRig rig;
  rig.build();
  rig.run(0.3);  // bring-up
  ASSERT_EQ(rig.sim.controller().state(), control::ControllerState::kHolding);
  rig.send(move_to(kGoal));
  ASSERT_TRUE(rig.wait_for([&] {
    rig.run(0.01);
    return rig.sim.controller().state() == control::ControllerState::kMoving;
  })) << "the move did not start: received "
      << rig.commands.received() << ", refused " << rig.commands.refused() << ", heard "
      << rig.heard.count("CDPR_SIM_COMMAND") << " commands, " << rig.heard.count("CDPR_SIM_SETPOINT") << " setpoints; "
      << [&] {
           rig.telemetry.flush();
           std::this_thread::sleep_for(std::chrono::milliseconds(200));
           std::string t;
           for (const auto& e : rig.heard.events)
             if (e.code == 100) t += e.text + "; ";
           return t;
         }();
  rig.run(3.0);
  EXPECT_EQ(rig.sim.controller().moves_completed(), 1u);
  rig.telemetry.flush();
  std::this_thread::sleep_for(std::chrono::milliseconds(100));
  std::lock_guard<std::mutex> lock(rig.heard.mutex);
  ASSERT_GE(rig.heard.plans.size(), 1u);
  const cdpr::plan_t& p = rig.heard.plans.back();
  EXPECT_EQ(p.status, 0);
  EXPECT_EQ(p.status_text, "accepted");
  EXPECT_EQ(p.law, "is");
  EXPECT_GT(p.f_max, p.f_min);
  EXPECT_EQ(p.impulses, 4);
  EXPECT_EQ(rig.commands.submitted(), 1u);
}

TEST(LcmMemq, BadCommandsAreRefusedWithAnEventAndNothingMoves) {
  MemqRig rig;
  rig.build();
  rig.run(0.3);
  const VecN<double> before = rig.sim.controller().commanded_lengths();
  cdpr::command_t c = move_to(kGoal);
  c.goal[1] = std::nan("");
  rig.send(c);
  c = move_to(test::pose(4.0, 3.0, -0.5, 0, 0, 0));  // far outside the workspace: beyond the reach bound
  rig.send(c);
  c = move_to(kGoal);
  c.shaper = "zvx";
  rig.send(c);
  c = move_to(kGoal);
  c.law = "fast";
  rig.send(c);
  rig.send(move_to(kStart));  // where it is: nothing to do
  const std::uint8_t garbage[5] = {1, 2, 3, 4, 5};
  rig.telemetry.lcm()->publish("CDPR_SIM_COMMAND", garbage, sizeof garbage);  // a malformed message
  ASSERT_TRUE(rig.wait_for([&] {
    rig.run(0.01);
    return rig.commands.refused() >= 6;
  })) << rig.commands.refused()
      << " refused of " << rig.commands.received();
  rig.run(0.5);
  rig.telemetry.flush();
  ASSERT_TRUE(rig.wait_for([&] {
    return rig.heard.refused_with("not finite") && rig.heard.refused_with("outside the robot's reach") &&
           rig.heard.refused_with("unknown shaper 'zvx'") && rig.heard.refused_with("unknown law 'fast'") &&
           rig.heard.refused_with("malformed") && rig.heard.refused_with("nothing to do");
  }));
  EXPECT_EQ(rig.sim.controller().state(), control::ControllerState::kHolding);
  for (int i = 0; i < 4; ++i) EXPECT_EQ(rig.sim.controller().commanded_lengths()[i], before[i]);  // nothing moved
  // A goal while a move runs is refused too; the running move goes on.
  rig.send(move_to(kGoal));
  ASSERT_TRUE(rig.wait_for([&] {
    rig.run(0.01);
    return rig.sim.controller().state() == control::ControllerState::kMoving;
  }));
  rig.send(move_to(kStart));
  ASSERT_TRUE(rig.wait_for([&] {
    rig.run(0.01);
    return rig.commands.refused() >= 7;
  }));
  rig.telemetry.flush();
  ASSERT_TRUE(rig.wait_for([&] { return rig.heard.refused_with("a goal is taken only when holding"); }));
  rig.run(3.0);
  EXPECT_EQ(rig.sim.controller().moves_completed(), 1u);
  // STOP, then QUICK_STOP, RESET, SHUTDOWN act through the same mailbox.
  cdpr::command_t q{};
  q.command = cdpr::command_t::QUICK_STOP;
  rig.send(q);
  ASSERT_TRUE(rig.wait_for([&] {
    rig.run(0.01);
    return rig.sim.controller().state() == control::ControllerState::kFault;
  }));
  q.command = cdpr::command_t::RESET;
  rig.send(q);
  ASSERT_TRUE(rig.wait_for([&] {
    rig.run(0.01);
    return rig.sim.controller().state() == control::ControllerState::kHolding;
  }));
  q.command = cdpr::command_t::SHUTDOWN;
  rig.send(q);
  ASSERT_TRUE(rig.wait_for([&] {
    rig.run(0.01);
    return rig.sim.controller().state() == control::ControllerState::kShutdown;
  }));
}

// The control thread with LCM on: the simulation's cycle, telemetry pushes and the command mailbox
// allocate nothing (the publisher's and the listener's threads may: they are not the cycle).
TEST(LcmMemq, NoHeapInTheControlThreadWithLcmOn) {
  MemqRig rig;
  rig.build();
  rig.run(0.3);
  rig.send(move_to(kGoal));
  ASSERT_TRUE(rig.wait_for([&] {
    rig.run(0.01);
    return rig.sim.controller().move_pending() || rig.sim.controller().state() == control::ControllerState::kMoving;
  }));
  t_allocations = 0;
  t_counting = true;
  for (int k = 0; k < 5000; ++k) rig.sim.process();  // the move, its arrival, holding; at 1 kHz
  t_counting = false;
  EXPECT_EQ(rig.sim.controller().moves_completed(), 1u);
  EXPECT_EQ(t_allocations, 0);
  std::printf("control thread with LCM on: %ld allocations over 5000 cycles (a move, its arrival, holding)\n",
              t_allocations);
}

}  // namespace

// The COMMAND decoder on its own (what the listener runs on every datagram): a good goal becomes a
// request; a string whose declared length is 0 (lcm-gen 1.3.1's decode would throw std::length_error
// and end the program; the fuzzer found it), a truncated message, an unknown law, a NaN goal are
// refused with the reason.
TEST(CommandDecoder, RefusesMalformedDatagramsWithTheReason) {
  host::MoveDefaults defaults;
  cdpr::command_t good{};
  good.command = cdpr::command_t::MOVE;
  const double goal[6] = {1.8, 0.5, -0.4, 0, 0, 0};
  for (int k = 0; k < 6; ++k) good.goal[k] = goal[k];
  good.law = "std";
  good.T = 2.0;
  auto encode = [](const cdpr::command_t& c) {
    std::vector<std::uint8_t> b(static_cast<std::size_t>(c.getEncodedSize()));
    c.encode(b.data(), 0, static_cast<int>(b.size()));
    return b;
  };
  cdpr::command_t out;
  MoveRequest req;
  std::string why;
  std::vector<std::uint8_t> b = encode(good);
  ASSERT_EQ(status_of(host::decode_command(b.data(), static_cast<int>(b.size()), 4, defaults, out, req), why),
            Status::kOk)
      << why;
  EXPECT_EQ(req.kind, LawKind::kStandard);
  EXPECT_DOUBLE_EQ(req.T, 2.0);
  EXPECT_DOUBLE_EQ(req.to[0], 1.8);
  // The law's length field (after fingerprint, utime, command, goal: byte 65) set to 0.
  std::vector<std::uint8_t> zero = b;
  zero[65] = zero[66] = zero[67] = zero[68] = 0;
  EXPECT_EQ(status_of(host::decode_command(zero.data(), static_cast<int>(zero.size()), 4, defaults, out, req), why),
            Status::kInvalidArgument);
  EXPECT_NE(why.find("malformed"), std::string::npos) << why;
  std::vector<std::uint8_t> negative = b;
  negative[65] = 0xff;
  EXPECT_EQ(
      status_of(host::decode_command(negative.data(), static_cast<int>(negative.size()), 4, defaults, out, req), why),
      Status::kInvalidArgument);
  EXPECT_EQ(status_of(host::decode_command(b.data(), static_cast<int>(b.size()) - 3, 4, defaults, out, req), why),
            Status::kInvalidArgument);
  cdpr::command_t bad_law = good;
  bad_law.law = "fast";
  b = encode(bad_law);
  EXPECT_EQ(status_of(host::decode_command(b.data(), static_cast<int>(b.size()), 4, defaults, out, req), why),
            Status::kInvalidArgument);
  EXPECT_NE(why.find("unknown law 'fast'"), std::string::npos) << why;
  cdpr::command_t nan_goal = good;
  nan_goal.goal[2] = std::nan("");
  b = encode(nan_goal);
  EXPECT_EQ(status_of(host::decode_command(b.data(), static_cast<int>(b.size()), 4, defaults, out, req), why),
            Status::kNotFinite);
}

}  // namespace cdpr
