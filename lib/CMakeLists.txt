# The firmware core: C++17, Eigen only, no heap, no exceptions, no I/O.
# Also built stand-alone by targets/baremetal for a Cortex-M7.
cmake_minimum_required(VERSION 3.20)
if(NOT TARGET Eigen3::Eigen)
  find_package(Eigen3 3.4 REQUIRED NO_MODULE)
endif()

# lib/src/<module>/ mirrors lib/include/cdpr/<module>/.
set(CDPR_CORE_SOURCES
  src/status.cpp
  src/winch/winch_params.cpp
  src/model/robot_validation.cpp
  src/kinematics/coordinate_split.cpp
  src/statics/hanging_guess.cpp
  src/dynamics/modal_analysis.cpp
  src/dynamics/equilibrium_analysis.cpp
  src/dynamics/internal_dynamics.cpp
  src/dynamics/internal_dynamics_stability.cpp
  src/dynamics/cable_elasticity.cpp
  src/motion/path_frequencies.cpp
  src/motion/trapezoidal_law.cpp
  src/motion/input_shaper.cpp
  src/motion/band_shaper.cpp
  src/motion/shaped_law.cpp
  src/motion/setpoint_generator.cpp
  src/motion/dry_run.cpp
  src/motion/planner.cpp
  src/motion/law_kind.cpp
  src/bus/canopen.cpp
  src/bus/cia402.cpp
  src/bus/winch_map.cpp
  src/bus/bus_load.cpp
  src/bus/master_context.cpp
  src/bus/master_config.cpp
  src/bus/sdo_configurator.cpp
  src/bus/heartbeat.cpp
  src/bus/cia402_drive.cpp
  src/bus/drive_master.cpp
  src/control/setpoint_supervisor.cpp
  src/control/move_check.cpp
  src/control/winch_controller.cpp)
if(NOT DEFINED CDPR_WERROR)
  set(CDPR_WERROR ON)
endif()
add_library(cdpr_core STATIC ${CDPR_CORE_SOURCES})
add_library(cdpr::core ALIAS cdpr_core)
target_include_directories(cdpr_core PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
                                            $<INSTALL_INTERFACE:include>)
set_target_properties(cdpr_core PROPERTIES EXPORT_NAME core OUTPUT_NAME cdpr_core)
target_link_libraries(cdpr_core PUBLIC Eigen3::Eigen)
target_compile_features(cdpr_core PUBLIC cxx_std_17)
# Warnings are errors in the firmware; exceptions and RTTI are off as on the target.
target_compile_options(cdpr_core PRIVATE -Wall -Wextra -Wpedantic -Wshadow -Wconversion -Wno-sign-conversion
                                         $<$<BOOL:${CDPR_WERROR}>:-Werror> -fno-exceptions -fno-rtti
                                         -Wno-maybe-uninitialized)  # GCC 12 false positives inside Eigen

# The same sources with Eigen's run-time allocation check on and assertions kept: the no-heap test
# links it, so Eigen aborts on any allocation inside the library (tests only; not installed).
if(CDPR_BUILD_TESTS)
  add_library(cdpr_core_nomalloc STATIC EXCLUDE_FROM_ALL ${CDPR_CORE_SOURCES})
  target_include_directories(cdpr_core_nomalloc PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
  target_link_libraries(cdpr_core_nomalloc PUBLIC Eigen3::Eigen)
  target_compile_definitions(cdpr_core_nomalloc PUBLIC EIGEN_RUNTIME_NO_MALLOC)
  target_compile_options(cdpr_core_nomalloc PRIVATE -UNDEBUG -O2 -fno-exceptions -fno-rtti)
endif()
