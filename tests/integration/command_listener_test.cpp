// The command listener as an attacker and a careless operator meet it (in process, memq://): only
// a command signed with a known key, with the program's current nonce and a fresh counter, on this
// program's channel, is taken; every other is refused with an event naming the check and nothing
// moves. A stop is latched: a flood of RESET cannot overwrite a QUICK_STOP, which acts at the next
// cycle. A goal is planned off the LCM thread, within bounds: T = 1e9 is refused naming T, and a STOP
// and a SHUTDOWN after it act. Refusals are rate-limited with a count of the suppressed.
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "cdpr/command_t.hpp"
#include "cdpr/event_t.hpp"
#include "cdpr/host/auth/command_auth.hpp"
#include "cdpr/host/lcm/command_answer.hpp"
#include "cdpr/host/lcm/command_listener.hpp"
#include "cdpr/host/lcm/lcm_observer.hpp"
#include "cdpr/control/winch_controller.hpp"
#include "cdpr/host/lcm/telemetry.hpp"
#include "cdpr/host/sim/simulation.hpp"
#include "cdpr/nonce_t.hpp"
#include "test_support.hpp"

namespace cdpr {
namespace {

using control::ControllerState;

const Vec6<double> kStart = test::pose(0.36, -0.82, -0.37, -0.35, 0.51, 0.12);
const Vec6<double> kGoal = test::pose(1.82, 0.55, -0.37, 0.38, -0.25, 0.0);

host::auth::Key make_key(unsigned char fill) {
  host::auth::Key k;
  for (auto& b : k.bytes) b = fill++;
  k.id = host::auth::key_id(k.bytes);
  return k;
}

struct Heard {
  std::mutex mutex;
  std::vector<std::string> refusals;
  std::vector<cdpr::event_t> events;  // every one, in order
  std::int64_t nonce = 0;
  int nonces = 0;
  void on_event(const lcm::ReceiveBuffer*, const std::string&, const cdpr::event_t* e) {
    std::lock_guard<std::mutex> lock(mutex);
    if (e->code == 100) refusals.push_back(e->text);
    events.push_back(*e);
  }
  // The texts of the events that answer the command (sender, counter), as cdpr-command --wait takes them.
  std::vector<std::string> answers(std::int64_t sender, std::int64_t counter) {
    std::lock_guard<std::mutex> lock(mutex);
    std::vector<std::string> out;
    for (const auto& e : events)
      if (e.command != 0 && e.sender == sender && e.counter == counter) out.push_back(e.name + ": " + e.text);
    return out;
  }
  std::size_t mark() {
    std::lock_guard<std::mutex> lock(mutex);
    return events.size();
  }
  std::string names() {
    std::lock_guard<std::mutex> lock(mutex);
    std::string t;
    for (const auto& e : events) t += e.name + "; ";
    return t;
  }
  void on_nonce(const lcm::ReceiveBuffer*, const std::string&, const cdpr::nonce_t* n) {
    std::lock_guard<std::mutex> lock(mutex);
    nonce = n->current;
    ++nonces;
  }
  int count(const std::string& words) {
    std::lock_guard<std::mutex> lock(mutex);
    int k = 0;
    for (const auto& r : refusals) k += r.find(words) != std::string::npos;
    return k;
  }
  std::string all() {
    std::lock_guard<std::mutex> lock(mutex);
    std::string t;
    for (const auto& r : refusals) t += r + "\n";
    return t;
  }
};

// The simulation with telemetry and a listener on one memq:// LCM, on the controller's prefix.
struct Rig {
  Robot robot = test::load_robot("unibo-4cable");
  host::Simulation sim;
  host::Telemetry telemetry;
  host::CommandListener commands;
  std::unique_ptr<host::LcmObserver> observer;  // the simulation's samples to LCM
  Heard heard;
  host::auth::Key key = make_key(1);
  std::int64_t counter = 0;

  void build(const host::CommandSecurity& security, const std::string& prefix = "CDPR_") {
    host::SimulationConfig sc;
    sc.controller = control::make_controller_config(robot, 1000.0, bus::WinchLimits{2.0, 10.0});
    EquilibriumAnalysis start;
    ASSERT_EQ(analyse_at_controlled(robot, test::controlled(4), kStart, AnalysisOptions{}, start), Status::kOk);
    const host::Error init = sim.init(robot, sc, start.pose, start.lengths);
    ASSERT_TRUE(init.is_ok()) << init.message;
    host::TelemetryConfig tc;
    tc.url = "memq://";
    tc.prefix = prefix;
    tc.block_when_full = true;
    const host::Error started = telemetry.start(tc, robot);
    ASSERT_TRUE(started.is_ok()) << started.message;
    commands.set_security(security);
    const host::Error listening = commands.start(telemetry, robot, sim.controller().limits(), host::MoveDefaults{});
    ASSERT_TRUE(listening.is_ok()) << listening.message;
    observer = std::make_unique<host::LcmObserver>(&telemetry, &commands);
    sim.set_observer(observer.get());
    telemetry.lcm()->subscribe(prefix + "EVENTS", &Heard::on_event, &heard);
    telemetry.lcm()->subscribe(prefix + "NONCE", &Heard::on_nonce, &heard);
    run(0.3);  // bring-up
    ASSERT_EQ(sim.controller().state(), ControllerState::kHolding);
    ASSERT_TRUE(wait_for([&] { return nonce() != 0; })) << "no nonce published";
  }
  void build_secure(const std::string& prefix = "CDPR_") {
    host::CommandSecurity s;
    s.keys.push_back(key);
    build(s, prefix);
  }
  void run(double seconds) {
    const long cycles = static_cast<long>(std::lround(seconds / sim.period()));
    for (long k = 0; k < cycles; ++k) ASSERT_EQ(sim.process(), Status::kOk);
  }
  template <class F>
  bool wait_for(F done, int ms = 4000) {
    for (int k = 0; k < ms / 10; ++k) {
      if (done()) return true;
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    return done();
  }
  // Runs the simulation 10 ms at a time until the controller is in `s` (`leaves`: no longer in it).
  bool run_until(ControllerState s, bool leaves = false) {
    return wait_for([&] {
      run(0.01);
      return (sim.controller().state() == s) != leaves;
    });
  }
  std::int64_t nonce() {
    std::lock_guard<std::mutex> lock(heard.mutex);
    return heard.nonce;
  }
  std::vector<std::uint8_t> sign(cdpr::command_t c, const host::auth::Key& k, const std::string& channel = "") {
    return host::auth::sign(k, telemetry.signer()->public_key(),
                            channel.empty() ? telemetry.prefix() + "COMMAND" : channel, ++counter, nonce(), c);
  }
  void publish(const std::vector<std::uint8_t>& bytes) {
    telemetry.lcm()->publish(telemetry.prefix() + "COMMAND", bytes.data(), static_cast<unsigned>(bytes.size()));
  }
  // Waits until the listener has taken `n` datagrams in all.
  bool handled(std::uint64_t n) {
    return wait_for([&] { return commands.received() >= n; });
  }
  // Refusal events are published by the telemetry thread.
  void settle() {
    telemetry.flush();
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  ~Rig() {
    commands.stop();
    telemetry.stop();
  }
};

cdpr::command_t command(std::int8_t what) {
  cdpr::command_t c{};
  c.command = what;
  return c;
}

cdpr::command_t move_to(const Vec6<double>& goal) {
  cdpr::command_t c = command(cdpr::command_t::MOVE);
  for (int k = 0; k < 6; ++k) c.goal[k] = goal[k];
  return c;
}

std::vector<std::uint8_t> unsigned_bytes(const cdpr::command_t& c) {
  std::vector<std::uint8_t> b(static_cast<std::size_t>(c.getEncodedSize()));
  c.encode(b.data(), 0, static_cast<int>(b.size()));
  return b;
}

TEST(CommandAuth, OnlyASignedFreshCommandMovesAndEachForgeryNamesItsCheck) {
  Rig rig;
  rig.build_secure();
  const auto good = rig.sign(move_to(kGoal), rig.key);
  std::vector<std::vector<std::uint8_t>> bad;
  bad.push_back(unsigned_bytes(move_to(kGoal)));          // forged: no key
  bad.push_back(rig.sign(move_to(kGoal), make_key(77)));  // another key (unknown sender)
  host::auth::Key same_id = make_key(99);
  same_id.id = rig.key.id;
  bad.push_back(rig.sign(move_to(kGoal), same_id));                        // a forger who knows the sender id
  bad.push_back(std::vector<std::uint8_t>(good.begin(), good.end() - 8));  // truncated MAC
  bad.push_back(rig.sign(move_to(kGoal), rig.key, "CDPR_SIM_COMMAND"));    // the simulation's channel
  for (const auto& b : bad) rig.publish(b);
  ASSERT_TRUE(rig.handled(bad.size()));
  rig.run(0.5);
  EXPECT_EQ(rig.sim.controller().state(), ControllerState::kHolding) << "a refused command moved the robot";
  rig.settle();
  EXPECT_EQ(rig.heard.count("not authenticated: unknown sender"), 2) << rig.heard.all();
  // (another channel's MAC is a bad MAC: no second MAC is computed to say which channel it was for)
  EXPECT_EQ(rig.heard.count("not authenticated: bad MAC"), 2) << rig.heard.all();
  EXPECT_EQ(rig.heard.count("not authenticated: truncated MAC"), 1) << rig.heard.all();
  EXPECT_EQ(rig.commands.refused_by(host::auth::Check::kUnknownSender), 2u);
  // The good one moves; the same datagram again (same nonce and counter) is a replay.
  rig.publish(good);
  ASSERT_TRUE(rig.run_until(ControllerState::kMoving)) << rig.heard.all();
  rig.run(3.5);
  EXPECT_EQ(rig.sim.controller().moves_completed(), 1u);
  rig.publish(good);
  ASSERT_TRUE(rig.handled(bad.size() + 2));
  rig.run(0.3);
  EXPECT_EQ(rig.sim.controller().state(), ControllerState::kHolding);
  rig.settle();
  EXPECT_EQ(rig.heard.count("not authenticated: replayed counter"), 1) << rig.heard.all();
  EXPECT_EQ(rig.commands.submitted(), 1u);
}

TEST(CommandAuth, ACommandRecordedBeforeARestartOrTwoSecondsAgoIsAStaleNonce) {
  std::vector<std::uint8_t> recorded;
  host::auth::Key key = make_key(1);
  {
    Rig first;
    first.build_secure();
    recorded = first.sign(command(cdpr::command_t::QUICK_STOP), first.key);
  }
  Rig restarted;  // the same key, a new run
  restarted.build_secure();
  restarted.publish(recorded);
  ASSERT_TRUE(restarted.handled(1));
  restarted.run(0.1);
  EXPECT_EQ(restarted.sim.controller().state(), ControllerState::kHolding);
  restarted.settle();
  EXPECT_EQ(restarted.heard.count("not authenticated: stale nonce"), 1) << restarted.heard.all();
  // Within one run: a command held back for two nonces is stale too.
  const auto late = restarted.sign(command(cdpr::command_t::QUICK_STOP), restarted.key);
  std::this_thread::sleep_for(std::chrono::milliseconds(2200));
  restarted.publish(late);
  ASSERT_TRUE(restarted.handled(2));
  restarted.run(0.1);
  EXPECT_EQ(restarted.sim.controller().state(), ControllerState::kHolding);
  restarted.settle();
  EXPECT_EQ(restarted.heard.count("not authenticated: stale nonce"), 2) << restarted.heard.all();
}

TEST(CommandAuth, WithoutAKeyNothingIsTakenNotEvenAStop) {
  Rig rig;
  rig.build(host::CommandSecurity{});  // no key, not insecure
  EXPECT_NE(rig.commands.security().describe().find("none taken"), std::string::npos);
  rig.publish(unsigned_bytes(command(cdpr::command_t::QUICK_STOP)));
  rig.publish(rig.sign(command(cdpr::command_t::QUICK_STOP), rig.key));
  ASSERT_TRUE(rig.handled(2));
  rig.run(0.1);
  EXPECT_EQ(rig.sim.controller().state(), ControllerState::kHolding);
  EXPECT_EQ(rig.commands.refused_by(host::auth::Check::kUnknownSender), 2u);
}

TEST(StopPath, AQuickStopInAFloodOfResetsActsAtTheNextCycle) {
  Rig rig;
  rig.build_secure();
  rig.publish(rig.sign(move_to(kGoal), rig.key));
  ASSERT_TRUE(rig.run_until(ControllerState::kMoving)) << rig.heard.all();
  rig.run(0.2);
  // While the cycle waits: 100 signed RESETs, the QUICK_STOP, 100 more (the old one-slot mailbox
  // kept the last). The listener takes them all before the next cycle.
  const std::uint64_t before = rig.commands.received();
  for (int k = 0; k < 100; ++k) rig.publish(rig.sign(command(cdpr::command_t::RESET), rig.key));
  rig.publish(rig.sign(command(cdpr::command_t::QUICK_STOP), rig.key));
  for (int k = 0; k < 100; ++k) rig.publish(rig.sign(command(cdpr::command_t::RESET), rig.key));
  ASSERT_TRUE(rig.handled(before + 201));
  ASSERT_EQ(rig.sim.process(), Status::kOk);  // one cycle: the latched quick stop acts in it
  ASSERT_EQ(rig.sim.process(), Status::kOk);
  EXPECT_EQ(rig.sim.controller().state(), ControllerState::kFault);
  rig.run(3.0);
  EXPECT_EQ(rig.sim.controller().moves_completed(), 0u) << "the move completed despite the quick stop";
}

TEST(StopPath, AGoalOfT1e9IsRefusedNamingTAndAStopAndAShutdownAfterItAct) {
  Rig rig;
  rig.build_secure();
  cdpr::command_t slow = move_to(kGoal);
  slow.T = 1e9;
  rig.publish(rig.sign(slow, rig.key));
  rig.publish(rig.sign(move_to(kGoal), rig.key));
  ASSERT_TRUE(rig.run_until(ControllerState::kMoving)) << rig.heard.all();
  rig.settle();
  EXPECT_EQ(rig.heard.count("T = 1e+09 s is outside its bound"), 1) << rig.heard.all();
  rig.run(0.3);
  rig.publish(rig.sign(command(cdpr::command_t::STOP), rig.key));
  ASSERT_TRUE(rig.run_until(ControllerState::kMoving, true));
  rig.run(3.0);
  EXPECT_EQ(rig.sim.controller().state(), ControllerState::kHolding);
  rig.publish(rig.sign(command(cdpr::command_t::SHUTDOWN), rig.key));
  ASSERT_TRUE(rig.run_until(ControllerState::kShutdown));
  const auto t0 = std::chrono::steady_clock::now();
  rig.commands.stop();
  EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(), 1.0);
}

// cdpr-command --wait printed "no answer" (exit 1) for a STOP and a SHUTDOWN that were carried out,
// and took any refusal as its answer: each command's answer is the controller's event for it, naming
// the command (sender, counter), and no other event names it.
TEST(StopPath, EachCommandIsAnsweredByTheControllersEventForItNamingIt) {
  Rig rig;
  rig.build_secure();
  const std::int64_t me = rig.key.id;
  rig.publish(rig.sign(move_to(kGoal), rig.key));
  const std::int64_t move = rig.counter;
  ASSERT_TRUE(rig.run_until(ControllerState::kMoving)) << rig.heard.all();
  rig.settle();
  const std::vector<std::string> started = rig.heard.answers(me, move);
  ASSERT_EQ(started.size(), 1u) << rig.heard.names();
  EXPECT_NE(started[0].find("move started"), std::string::npos) << started[0];
  rig.run(0.3);
  rig.publish(rig.sign(command(cdpr::command_t::STOP), rig.key));
  const std::int64_t stop = rig.counter;
  ASSERT_TRUE(rig.run_until(ControllerState::kMoving, true));
  rig.settle();
  const std::vector<std::string> stopped = rig.heard.answers(me, stop);
  ASSERT_EQ(stopped.size(), 1u) << rig.heard.names();
  EXPECT_NE(stopped[0].find("shaped stop along the path"), std::string::npos) << stopped[0];
  EXPECT_EQ(rig.heard.answers(me, move).size(), 1u) << "a stop's event answered the move too";
  rig.run(3.0);
  ASSERT_EQ(rig.sim.controller().state(), ControllerState::kHolding);
  // A STOP while holding is refused by the controller's gate: that refusal is its answer.
  rig.publish(rig.sign(command(cdpr::command_t::STOP), rig.key));
  const std::int64_t idle_stop = rig.counter;
  ASSERT_TRUE(rig.handled(3));
  rig.run(0.05);
  rig.settle();
  const std::vector<std::string> refused = rig.heard.answers(me, idle_stop);
  ASSERT_EQ(refused.size(), 1u) << rig.heard.names();
  EXPECT_NE(refused[0].find("command refused: stop"), std::string::npos) << refused[0];
  rig.publish(rig.sign(command(cdpr::command_t::SHUTDOWN), rig.key));
  const std::int64_t shutdown = rig.counter;
  ASSERT_TRUE(rig.run_until(ControllerState::kShutdown));
  rig.run(0.05);
  rig.settle();
  const std::vector<std::string> off = rig.heard.answers(me, shutdown);
  ASSERT_EQ(off.size(), 1u) << rig.heard.names();
  EXPECT_NE(off[0].find("drives disabled"), std::string::npos) << off[0];
}

TEST(StopPath, AGoalArrivingWhileAnotherIsPlannedIsRefusedAsBusy) {
  Rig rig;
  rig.build_secure();
  rig.publish(rig.sign(move_to(kGoal), rig.key));
  rig.publish(rig.sign(move_to(kGoal), rig.key));
  ASSERT_TRUE(rig.handled(2));
  rig.settle();
  EXPECT_EQ(rig.heard.count("busy: another goal is being planned"), 1) << rig.heard.all();
}

TEST(Refusals, AFloodIsReportedAtTenEventsASecondWithACountOfTheRest) {
  Rig rig;
  rig.build_secure();
  const std::vector<std::uint8_t> junk(40, 0x5a);
  std::uint64_t sent = 0;
  for (int round = 0; round < 8; ++round) {  // 8 x 200, bounded
    for (int k = 0; k < 200; ++k) rig.publish(junk);
    sent += 200;
    ASSERT_TRUE(rig.handled(sent));
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(1200));  // the next tick reports the rest
  rig.settle();
  const int shown = rig.heard.count("not authenticated: malformed");
  EXPECT_GE(shown, 1);
  EXPECT_LE(shown, 30) << "refusals are not rate-limited";
  EXPECT_GE(rig.heard.count("more commands refused within the last second"), 1) << rig.heard.all();
  EXPECT_EQ(rig.commands.refused(), sent);
  EXPECT_EQ(rig.commands.suppressed() + static_cast<std::uint64_t>(shown), sent);
}

}  // namespace
}  // namespace cdpr
