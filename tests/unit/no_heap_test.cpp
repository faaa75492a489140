// No heap in the model: IK, Jacobians, both equilibrium problems, stiffness and modal analysis
// make no allocation. Proven twice: counted malloc/operator new calls are 0, and Eigen runs with
// EIGEN_RUNTIME_NO_MALLOC (this binary compiles lib/ itself with that flag and assertions on).
#include <cstdlib>
#include <new>

#include <gtest/gtest.h>

#include "cdpr/dynamics/equilibrium_analysis.hpp"
#include "cdpr/kinematics/constraint_manifold.hpp"
#include "cdpr/motion/planner.hpp"
#include "bus_rig.hpp"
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
extern "C" void free(void* p) { __libc_free(p); }
void* operator new(size_t size) {
  count();
  if (void* p = __libc_malloc(size ? size : 1)) return p;
  throw std::bad_alloc();
}
void* operator new[](size_t size) { return operator new(size); }
void operator delete(void* p) noexcept { __libc_free(p); }
void operator delete[](void* p) noexcept { __libc_free(p); }
void operator delete(void* p, size_t) noexcept { __libc_free(p); }
void operator delete[](void* p, size_t) noexcept { __libc_free(p); }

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
    const Vec6<double> pose = robot.n == 4 ? test::pose(1.08, -0.17, -0.10, 0, 0, 0.07)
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

// The control path of the motion module: planning, the dry run in start() and every update().
TEST(NoHeap, PlanningAndSetpointUpdatesDoNotAllocate) {
  const Robot robot = test::load_robot("unibo-4cable");
  MoveRequest request;
  request.from = test::pose(0.36, -0.82, -0.37, -0.35, 0.51, 0.12);
  request.to = test::pose(1.82, 0.55, -0.37, 0.38, -0.25, 0.0);
  ASSERT_EQ(default_controlled_split(4, request.controlled), Status::kOk);
  request.shaper = ShaperChoice::kBand;
  request.hold_time = 0.2;
  static Plan plan;
  static PlanReport report;
  static SetpointGenerator generator;
  static Setpoint setpoint;
  Status planned, started, updated = Status::kOk;
  long allocations = -1;
  int updates = 0;
  {
    NoHeap guard;
    planned = plan_move(robot, request, plan, report);
    plan.stream_tensions = true;
    started = generator.start(robot, plan);
    for (int k = 0; k <= 2600 && updated == Status::kOk; k += 7) {
      updated = generator.update(k * 1e-3, setpoint);
      ++updates;
    }
    allocations = g_allocations;
  }
  EXPECT_EQ(planned, Status::kOk);
  EXPECT_EQ(started, Status::kOk);
  EXPECT_EQ(updated, Status::kOk);
  EXPECT_GT(updates, 300);
  EXPECT_EQ(allocations, 0);
}

// DriveMaster::process through bring-up, streaming and a fault: only the master's calls are
// counted (the virtual drives and the loopback bus are host code and may allocate).
TEST(NoHeap, DriveMasterProcessDoesNotAllocate) {
  static test::BusRig rig;
  rig.build(4);
  long allocations = 0;
  std::vector<bus::CanFrame> rx;
  rx.reserve(256);
  auto cycle = [&] {
    rx.clear();
    rig.master_port->receive(rx);
    rig.last_tx.clear();
    {
      NoHeap guard;
      rig.master.process(rig.now, rx.data(), static_cast<int>(rx.size()), rig.last_tx);
      allocations += g_allocations;
    }
    for (int k = 0; k < rig.last_tx.count; ++k) rig.master_port->send(rig.last_tx.frames[k]);
    for (size_t i = 0; i < rig.drives.size(); ++i) {
      std::vector<bus::CanFrame> in, out;
      rig.drive_ports[i]->receive(in);
      rig.drives[i].process(rig.now, in, out);
      for (const auto& f : out) rig.drive_ports[i]->send(f);
    }
    rig.now += 1000;
  };
  for (int k = 0; k < 2000 && rig.master.state() != bus::MasterState::kOperational; ++k) cycle();
  ASSERT_EQ(rig.master.state(), bus::MasterState::kOperational);
  double l[4];
  for (int i = 0; i < 4; ++i) l[i] = rig.master.actual_length(i);
  for (int k = 0; k < 500; ++k) {
    for (double& x : l) x += 1e-4;
    {
      NoHeap guard;
      rig.master.set_target_lengths(l, 4);
      allocations += g_allocations;
    }
    cycle();
  }
  rig.drives[1].inject_emergency(0x8611);
  for (int k = 0; k < 10; ++k) cycle();
  EXPECT_EQ(rig.master.state(), bus::MasterState::kFault);
  EXPECT_EQ(allocations, 0);
}

}  // namespace
}  // namespace cdpr
