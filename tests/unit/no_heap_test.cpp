// No heap in the model: IK, Jacobians, both equilibrium problems, stiffness and modal analysis
// make no allocation. Proven twice: counted malloc/operator new calls are 0, and Eigen runs with
// EIGEN_RUNTIME_NO_MALLOC (this binary compiles lib/ itself with that flag and assertions on).
#include <cstdlib>
#include <new>

#include <gtest/gtest.h>

#include "cdpr/dynamics/equilibrium_analysis.hpp"
#include "cdpr/kinematics/constraint_manifold.hpp"
#include "cdpr/host/can/bus_cycle.hpp"
#include "cdpr/host/can/can_port.hpp"
#include "cdpr/control/winch_controller.hpp"
#include "cdpr/motion/planner.hpp"
#include "cdpr/host/sim/drive_simulator.hpp"
#include "test_support.hpp"

extern "C" void* __libc_malloc(size_t);
extern "C" void* __libc_calloc(size_t, size_t);
extern "C" void* __libc_realloc(void*, size_t);
extern "C" void __libc_free(void*);

namespace {
bool g_counting = false;
long g_allocations = 0;
void count() {
  if (g_counting) ++g_allocations;
}
}  // namespace

// Interpose the C allocator and the C++ one for the whole binary.
extern "C" void* malloc(size_t size) {
  count();
  return __libc_malloc(size);
}
extern "C" void* calloc(size_t n, size_t size) {
  count();
  return __libc_calloc(n, size);
}
extern "C" void* realloc(void* p, size_t size) {
  count();
  return __libc_realloc(p, size);
}
extern "C" void free(void* p) {
  __libc_free(p);
}
void* operator new(size_t size) {
  count();
  if (void* p = __libc_malloc(size ? size : 1)) return p;
  throw std::bad_alloc();
}
void* operator new[](size_t size) {
  return operator new(size);
}
void operator delete(void* p) noexcept {
  __libc_free(p);
}
void operator delete[](void* p) noexcept {
  __libc_free(p);
}
void operator delete(void* p, size_t) noexcept {
  __libc_free(p);
}
void operator delete[](void* p, size_t) noexcept {
  __libc_free(p);
}

namespace cdpr {
namespace {

// Counts allocations and forbids Eigen's for the lifetime of the guard.
struct NoHeap {
  NoHeap() {
    g_allocations = 0;
    g_counting = true;
    Eigen::internal::set_is_malloc_allowed(false);
  }
  ~NoHeap() {
    Eigen::internal::set_is_malloc_allowed(true);
    g_counting = false;
  }
};

TEST(NoHeap, TheCounterSeesAllocations) {
  long seen;
  {
    g_allocations = 0;
    g_counting = true;
    void* p = std::malloc(16);
    int* q = new int(3);
    g_counting = false;
    seen = g_allocations;
    std::free(p);
    delete q;
  }
  EXPECT_EQ(seen, 2);  // the counter is live, so 0 below means something
#ifndef EIGEN_RUNTIME_NO_MALLOC
  FAIL() << "this test must be built with EIGEN_RUNTIME_NO_MALLOC";
#endif
  EXPECT_TRUE(Eigen::internal::is_malloc_allowed());
}

// Eigen's own guard is live: a dynamic matrix inside the guard aborts.
TEST(NoHeapDeathTest, EigenRefusesToAllocateInsideTheGuard) {
  EXPECT_DEATH(
      {
        NoHeap guard;
        Eigen::MatrixXd m(8, 8);
        m.setZero();
      },
      "is_malloc_allowed");
}

TEST(NoHeap, ModelCallsDoNotAllocate) {
  for (const char* name : {"unibo-4cable", "unibo-3cable", "unibo-2cable"}) {
    const Robot robot = test::load_robot(name);
    CoordinateSplit controlled;
    ASSERT_EQ(default_controlled_split(robot.n, controlled), Status::kOk);
    const Vec6<double> pose = robot.n == 4   ? test::pose(1.08, -0.17, -0.10, 0, 0, 0.07)
                              : robot.n == 3 ? test::pose(1.07, -0.85, -0.40, 0, 0, 0)
                                             : test::pose(0.83, -0.54, -0.67, 0, 0, 0);
    long allocations = -1;
    Status st1, st2, st3, st4, st5;
    double f0 = 0;
    {
      NoHeap guard;
      PoseKinematics<double> kin;
      st1 = compute_pose_kinematics(robot, pose, kin);
      EquilibriumAnalysis a;
      st2 = analyse_at_controlled(robot, controlled, pose, AnalysisOptions{}, a);
      const VecN<double> lengths = a.lengths;
      EquilibriumAnalysis b;
      st3 = analyse_at_lengths(robot, lengths, pose, AnalysisOptions{}, b);
      Vec6<double> z = b.pose;
      st4 = solve_dependent_coordinates(robot, lengths, b.free_motion.split, z, kin);
      // An unstable start exercises the restart search too.
      Vec6<double> flipped = pose;
      flipped[3] += 3.0;
      EquilibriumAnalysis c;
      st5 = analyse_at_lengths(robot, lengths, flipped, AnalysisOptions{}, c);
      f0 = b.modal.frequencies_hz[0];
      allocations = g_allocations;
    }
    EXPECT_EQ(st1, Status::kOk);
    EXPECT_EQ(st2, Status::kOk);
    EXPECT_EQ(st3, Status::kOk);
    EXPECT_EQ(st4, Status::kOk);
    (void)st5;
    EXPECT_GT(f0, 0.0);
    EXPECT_EQ(allocations, 0) << name;
  }
}

// The control path of the motion module: planning, the dry run in start() and every process().
TEST(NoHeap, PlanningAndSetpointUpdatesDoNotAllocate) {
  const Robot robot = test::load_robot("unibo-4cable");
  MoveRequest request;
  request.from = test::pose(0.36, -0.82, -0.37, -0.35, 0.51, 0.12);
  request.to = test::pose(1.82, 0.55, -0.37, 0.38, -0.25, 0.0);
  ASSERT_EQ(default_controlled_split(4, request.controlled), Status::kOk);
  request.shaper = ShaperKind::kBand;
  request.hold_time = 0.2;
  static Plan plan;
  static PlanReport report;
  static SetpointGenerator generator;
  static Setpoint setpoint;
  Status planned, started, elastic_started, started_again, updated = Status::kOk;
  long allocations = -1;
  int updates = 0;
  {
    NoHeap guard;
    planned = plan_move(robot, request, plan, report);
    plan.stream_tensions = true;
    started = generator.check_and_arm(robot, plan);
    // The dry run with elastic cables: the axial-dynamics filter at every period.
    static Plan elastic;
    elastic = plan;
    elastic.elasticity = CableElasticity{1e5, 0.05};
    elastic_started = generator.check_and_arm(robot, elastic);
    started_again = generator.check_and_arm(robot, plan);
    for (int k = 0; k <= 2600 && updated == Status::kOk; k += 7) {
      updated = generator.process(k * 1e-3, setpoint);
      ++updates;
    }
    allocations = g_allocations;
  }
  EXPECT_EQ(planned, Status::kOk);
  EXPECT_EQ(started, Status::kOk);
  EXPECT_EQ(elastic_started, Status::kOk);
  EXPECT_EQ(started_again, Status::kOk);
  EXPECT_EQ(updated, Status::kOk);
  EXPECT_GT(updates, 300);
  EXPECT_EQ(allocations, 0);
}

// The whole simulated cycle, as winch-controller and the host simulation run it (host::run_bus_cycle): the loopback
// port, WinchController::process (setpoints, supervision, the drive master), the simulated drives, the event queue.
// Over more than 100 000 cycles with moves, a fault mid-move, a reset and a stop: not one allocation, and Eigen
// forbidden to allocate throughout. The planning between moves runs inside the guard too (it is heap-free as well).
TEST(NoHeap, TheWholeSimulatedCycleDoesNotAllocate) {
  const Robot robot = test::load_robot("unibo-4cable");
  static control::ControllerConfig config;
  config = control::make_controller_config(robot, 1000.0, bus::WinchLimits{1.5, 10.0});
  static control::WinchController controller;
  ASSERT_EQ(controller.init(robot, config), Status::kOk);
  const Vec6<double> a = test::pose(0.36, -0.82, -0.37, -0.35, 0.51, 0.12);
  const Vec6<double> b = test::pose(1.82, 0.55, -0.37, 0.38, -0.25, 0.0);
  static EquilibriumAnalysis start;
  ASSERT_EQ(analyse_at_controlled(robot, test::controlled(4), a, AnalysisOptions{}, start), Status::kOk);
  static host::LoopbackBus loopback;
  static std::unique_ptr<host::CanPort> port = loopback.attach();
  static host::DriveSimulator drives;
  const host::Error e = drives.init(robot, start.lengths,
                                    []() -> host::Result<std::unique_ptr<host::CanPort>> { return loopback.attach(); });
  ASSERT_FALSE(e) << e.message;
  ASSERT_EQ(controller.start(), Status::kOk);

  static bus::FrameBuffer rx, tx;
  static MoveRequest request;
  static Plan plan;
  static PlanReport report;
  static control::CheckedMove move;
  static EquilibriumAnalysis here;
  request.controlled = test::controlled(4);
  request.hold_time = 0.5;
  std::uint64_t now = 1000;
  long cycles = 0, allocations = 0;
  int faults = 0, resets = 0, completed_before_fault = 0, stops = 0, events = 0, step_failures = 0;
  bool planned_ok = true;
  Status last_plan = Status::kOk, last_check = Status::kOk, last_submit = Status::kOk, last_analysis = Status::kOk;
  // A move from wherever the platform hangs now to `goal`, planned and checked.
  auto plan_to = [&](const Vec6<double>& goal) {
    VecN<double> lengths(4);
    for (int i = 0; i < 4; ++i) lengths[i] = controller.commanded_lengths()[i];
    request.from = goal;  // overwritten below; a guess for the equilibrium
    // The last pose streamed is the best guess of where the platform hangs.
    const Vec6<double> guess = controller.setpoint().pose.norm() > 0 ? controller.setpoint().pose : start.pose;
    last_analysis = analyse_at_lengths(robot, lengths, guess, AnalysisOptions{}, here);
    if (last_analysis != Status::kOk) return false;
    request.from = here.pose;
    request.to = goal;
    last_plan = plan_move(robot, request, plan, report);
    if (last_plan != Status::kOk) return false;
    last_check = control::check_move(robot, controller.limits(), plan, move);
    if (last_check != Status::kOk) return false;
    last_submit = controller.submit(move);
    return last_submit == Status::kOk;
  };
  {
    NoHeap guard;
    for (; cycles < 101000; ++cycles) {
      // The programs' one cycle (receive, step, discard on a fault, send), the drives behind the port.
      if (host::run_bus_cycle(controller, *port, now, rx, tx, [](std::uint64_t t) { drives.process(t); }) !=
          Status::kOk)
        ++step_failures;
      control::Event e;
      while (controller.pop_event(e)) {
        ++events;
        if (e.code == control::EventCode::kFault) ++faults;
      }
      now += 1000;
      const control::ControllerState s = controller.state();
      // The script: A→B, B→A (a drive fault mid-move), reset, A'→B with a stop, then hold.
      if (s == control::ControllerState::kHolding) {
        const std::uint32_t done = controller.moves_completed();
        if (done == 0 && faults == 0 && cycles > 100 && controller.move_time() == 0.0)
          planned_ok &= plan_to(b);
        else if (done == 1 && faults == 0)
          planned_ok &= plan_to(a);
        else if (faults == 1 && resets == 1 && stops == 0 && done == completed_before_fault)
          planned_ok &= plan_to(b);
      }
      if (s == control::ControllerState::kMoving && controller.moves_completed() == 1 && faults == 0 &&
          controller.move_time() > 0.3) {
        completed_before_fault = 1;
        drives.drive(1).inject_emergency(0x2310);
      }
      if (s == control::ControllerState::kFault && resets == 0 && cycles % 500 == 0) {
        controller.reset_fault();
        ++resets;
      }
      if (s == control::ControllerState::kMoving && resets == 1 && stops == 0 && controller.move_time() > 0.6) {
        controller.stop_move();
        ++stops;
      }
    }
    allocations = g_allocations;
  }
  EXPECT_TRUE(planned_ok) << status_name(last_analysis) << " " << status_name(last_plan) << " "
                          << status_name(last_check) << " " << status_name(last_submit);
  EXPECT_GE(cycles, 100000);
  EXPECT_EQ(faults, 1);
  EXPECT_EQ(resets, 1);
  EXPECT_EQ(stops, 1);
  EXPECT_EQ(controller.moves_completed(), 2u);  // A→B, and the stopped one (it ends at rest, held)
  EXPECT_EQ(controller.state(), control::ControllerState::kHolding);
  EXPECT_GT(events, 10);
  EXPECT_EQ(step_failures, 0);
  EXPECT_EQ(allocations, 0);
  std::printf(
      "whole simulated cycle: %ld cycles (bring-up, 3 moves, a drive fault mid-move, a reset, a shaped stop), "
      "%d events, %ld allocations\n",
      cycles, events, allocations);
}

}  // namespace
}  // namespace cdpr
