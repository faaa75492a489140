# host/: the Linux parts. Headers under host/include/cdpr/host/<module>/ ("cdpr/host/sim/plant.hpp"),
# sources under host/<module>/. Each folder is one library (cdpr::host_<folder>, exported), and
# cdpr::host is all of them. Dependencies point one way, as docs/architecture.md draws them (and
# tests/rules/include_rules_check.py checks): io, control, can → sim → config → canopen, auth → lcm →
# app → calibration; estimation and identification beside them. winch-controller and cdpr-sim need
# neither Ceres nor a JDK: estimation, identification (Ceres) and the lcm-spy types jar (Java) are each
# behind an option.
find_package(Threads REQUIRED)
find_package(yaml-cpp REQUIRED)
find_package(CLI11 REQUIRED)

set(CDPR_HOST_LIBRARIES "" CACHE INTERNAL "")
function(cdpr_host_library name)
  cmake_parse_arguments(A "" "" "SOURCES;PUBLIC;PRIVATE" ${ARGN})
  add_library(cdpr_host_${name} STATIC ${A_SOURCES})
  add_library(cdpr::host_${name} ALIAS cdpr_host_${name})
  target_include_directories(cdpr_host_${name} PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/host/include>
                                                       $<INSTALL_INTERFACE:include>)
  target_link_libraries(cdpr_host_${name} PUBLIC cdpr::core ${A_PUBLIC} PRIVATE ${A_PRIVATE})
  target_compile_options(cdpr_host_${name} PRIVATE -Wall -Wextra $<$<BOOL:${CDPR_WERROR}>:-Werror>)
  set_target_properties(cdpr_host_${name} PROPERTIES EXPORT_NAME host_${name})
  set(CDPR_HOST_LIBRARIES ${CDPR_HOST_LIBRARIES} cdpr_host_${name} CACHE INTERNAL "")
endfunction()

# Files written whole (temporary name, fsync, rename) or streamed in whole records (issue 20).
find_package(fmt REQUIRED)
cdpr_host_library(io SOURCES io/atomic_file.cpp io/gnuplot_plot.cpp io/bounded_file.cpp PRIVATE fmt::fmt)
# The controller's words for people and the records the programs keep of a plan (no I/O).
cdpr_host_library(control SOURCES control/event_text.cpp)
# CAN ports (loopback; SocketCAN where the kernel has it) and the one bus cycle.
cdpr_host_library(can SOURCES can/loopback_bus.cpp can/socketcan_port.cpp can/bus_cycle.cpp)
# The simulated robot: the 6-DoF plant on elastic cables, the simulated CiA 402 drives, and the
# lock-step simulation of controller, bus, drives and plant (no telemetry).
cdpr_host_library(sim SOURCES sim/plant.cpp sim/virtual_drive.cpp sim/virtual_drive_objects.cpp sim/drive_simulator.cpp
                  sim/simulation.cpp PUBLIC cdpr::host_can cdpr::host_control)
# Robot files (YAML); the sim: section is the plant's settings, checked by the plant's own rules.
cdpr_host_library(config SOURCES config/robot_file.cpp config/authors_robot.cpp config/yaml_keys.cpp config/robot_file_edit.cpp config/controlled_coordinates.cpp config/workspace_region.cpp PUBLIC cdpr::host_io cdpr::host_sim PRIVATE yaml-cpp)
# Before issue 36 the bus, the drives and the simulation were libraries of their own: the old names
# stay as aliases of what they held, for users' CMake files.
foreach(old bus simulation)
  add_library(cdpr_host_${old} INTERFACE)
  add_library(cdpr::host_${old} ALIAS cdpr_host_${old})
  target_link_libraries(cdpr_host_${old} INTERFACE cdpr_host_sim)
  set_target_properties(cdpr_host_${old} PROPERTIES EXPORT_NAME host_${old})
endforeach()
set(CDPR_HOST_ALIASES cdpr_host_bus cdpr_host_simulation CACHE INTERNAL "")
# CANopen files (CiA 306): EDS/DCF read with inih, the DCF of what the master configures, the check
# of a vendor EDS before bring-up.
find_package(PkgConfig REQUIRED)
pkg_check_modules(INIH REQUIRED IMPORTED_TARGET inih)
find_package(fmt REQUIRED)
cdpr_host_library(canopen SOURCES canopen/device_description.cpp canopen/drive_configuration.cpp
                  PUBLIC cdpr::host_sim cdpr::host_config PRIVATE fmt::fmt PkgConfig::INIH)
# LCM types, telemetry and commands, and the observer that adapts the loops' samples.
add_subdirectory(lcm)
# Authenticated commands: key files, the MAC, nonces and counters (libsodium).
find_package(PkgConfig REQUIRED)
pkg_check_modules(SODIUM REQUIRED IMPORTED_TARGET libsodium)
cdpr_host_library(auth SOURCES auth/command_auth.cpp auth/identity.cpp auth/operators.cpp PUBLIC cdpr::lcm_types cdpr::host_io PRIVATE PkgConfig::SODIUM yaml-cpp)
# The programs' runner: shared options, prepare_run, the loop with its clocks (winch-controller, cdpr-sim).
cdpr_host_library(app SOURCES app/program_options.cpp app/run_setup.cpp app/runner.cpp app/bus_loop.cpp
                  app/lcm_session.cpp PUBLIC cdpr::host_config cdpr::host_canopen cdpr::host_lcm cdpr::host_sim CLI11::CLI11)

# Frequency estimation from oscillation records (the paper's FFT pipeline; matrix pencil + Ceres)
# and free-oscillation experiments on the plant. Never in the cycle.
if(CDPR_BUILD_ESTIMATION)
  find_package(fmt REQUIRED)
  find_package(Ceres 2.1 REQUIRED)
  cdpr_host_library(estimation SOURCES estimation/oscillation_record.cpp estimation/fft_estimator.cpp
                    estimation/damped_sinusoid_fit.cpp estimation/pencil_estimator.cpp estimation/mode_pairing.cpp
                    estimation/free_oscillation.cpp estimation/oscillation_campaign.cpp
                    estimation/mocap_export.cpp estimation/marker_repair.cpp estimation/record_import.cpp
                    estimation/pushed_oscillation.cpp estimation/free_decays.cpp
                    PUBLIC cdpr::host_sim Ceres::ceres PRIVATE cdpr::host_io fmt::fmt)
endif()
# Parameter identification from measured lengths and frequencies (Ceres, Jets through lib's model).
if(CDPR_BUILD_IDENTIFICATION)
  find_package(fmt REQUIRED)
  find_package(nlohmann_json 3 REQUIRED)
  find_package(Ceres 2.1 REQUIRED)
  cdpr_host_library(identification SOURCES identification/experiment_rows.cpp identification/parameters.cpp
                    identification/row_model.cpp identification/identification.cpp identification/cross_validation.cpp
                    identification/nested_cross_validation.cpp
                    PUBLIC Ceres::ceres PRIVATE cdpr::host_io fmt::fmt nlohmann_json::nlohmann_json)
endif()

# The robot calibrates itself (--calibrate in both programs): poses chosen for information, the
# excitation by the winches, the drives' torque records, the pencil, the identification.
if(CDPR_BUILD_ESTIMATION AND CDPR_BUILD_IDENTIFICATION)
  cdpr_host_library(calibration SOURCES calibration/calibration_plan.cpp calibration/calibration_recorder.cpp
                    calibration/calibration_analysis.cpp calibration/calibration_run.cpp
                    calibration/mode_tensions.cpp
                    PUBLIC cdpr::host_app cdpr::host_estimation cdpr::host_identification nlohmann_json::nlohmann_json
                    PRIVATE cdpr::host_io fmt::fmt)
endif()

# cdpr::host: every host library built.
add_library(cdpr_host INTERFACE)
add_library(cdpr::host ALIAS cdpr_host)
target_link_libraries(cdpr_host INTERFACE ${CDPR_HOST_LIBRARIES})
set_target_properties(cdpr_host PROPERTIES EXPORT_NAME host)

# The host parts the no-heap test compiles with Eigen's allocation check (tests only).
if(CDPR_BUILD_TESTS)
  add_library(cdpr_host_nomalloc STATIC EXCLUDE_FROM_ALL config/robot_file.cpp config/authors_robot.cpp config/yaml_keys.cpp io/atomic_file.cpp can/loopback_bus.cpp can/bus_cycle.cpp
              sim/virtual_drive.cpp sim/virtual_drive_objects.cpp
              sim/drive_simulator.cpp)
  target_include_directories(cdpr_host_nomalloc PUBLIC ${PROJECT_SOURCE_DIR}/host/include)
  target_link_libraries(cdpr_host_nomalloc PUBLIC cdpr_core_nomalloc PRIVATE yaml-cpp)
  target_compile_options(cdpr_host_nomalloc PRIVATE -UNDEBUG -O2)
endif()
