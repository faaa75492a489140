find_package(GTest REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
include(GoogleTest)

# Shared test helpers: paths to the repository, the robot files and ../shared.
# The shared data (the authors' experiments) lies beside the main checkout; a git worktree elsewhere
# points at it with -DCDPR_SHARED_DIR=/abs/path. Tests that need it skip when it is absent.
set(CDPR_SHARED_DIR "${PROJECT_SOURCE_DIR}/../shared" CACHE PATH "the shared data folder (../shared by default)")
add_library(cdpr_test_support INTERFACE)
target_include_directories(cdpr_test_support INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/support)
target_compile_definitions(cdpr_test_support INTERFACE
  CDPR_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  CDPR_SHARED_DIR="${CDPR_SHARED_DIR}")
target_link_libraries(cdpr_test_support INTERFACE cdpr::core cdpr::host_config GTest::gtest GTest::gtest_main)

function(cdpr_test name label)
  add_executable(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE cdpr_test_support nlohmann_json::nlohmann_json)
  target_compile_options(${name} PRIVATE -Wall -Wextra)
  gtest_discover_tests(${name} PROPERTIES LABELS ${label} DISCOVERY_TIMEOUT 60)
endfunction()

cdpr_test(test_rotation unit unit/rotation_test.cpp)
cdpr_test(test_swivel_pulley unit unit/swivel_pulley_test.cpp)
cdpr_test(test_jacobians unit unit/jacobians_test.cpp)
cdpr_test(test_internal_dynamics unit unit/internal_dynamics_test.cpp)
cdpr_test(test_statics unit unit/statics_test.cpp)
cdpr_test(test_elastic_catenary unit unit/elastic_catenary_test.cpp)
cdpr_test(test_catenary_equilibrium unit unit/catenary_equilibrium_test.cpp)
cdpr_test(test_string_modes unit unit/string_modes_test.cpp)
cdpr_test(test_catenary_modes unit unit/catenary_modes_test.cpp)
cdpr_test(test_stiffness unit unit/stiffness_test.cpp)
cdpr_test(test_modal unit unit/modal_test.cpp)
cdpr_test(test_cable_elasticity unit unit/cable_elasticity_test.cpp)
cdpr_test(test_input_shaper unit unit/input_shaper_test.cpp)
# The band shaper against an independent LP solver: GLPK (libglpk-dev, in tools/scripts/setup.sh).
find_path(GLPK_INCLUDE_DIR glpk.h REQUIRED)
find_library(GLPK_LIBRARY glpk REQUIRED)
cdpr_test(test_band_shaper unit unit/band_shaper_test.cpp)
cdpr_test(test_latency_histogram unit unit/latency_histogram_test.cpp)
cdpr_test(test_ring_buffer unit unit/ring_buffer_test.cpp)
target_include_directories(test_band_shaper PRIVATE ${GLPK_INCLUDE_DIR})
target_link_libraries(test_band_shaper PRIVATE ${GLPK_LIBRARY})
# Its LP solver on its own (solver/dense_simplex.hpp), against GLPK too.
cdpr_test(test_dense_simplex unit unit/dense_simplex_test.cpp)
target_include_directories(test_dense_simplex PRIVATE ${GLPK_INCLUDE_DIR})
target_link_libraries(test_dense_simplex PRIVATE ${GLPK_LIBRARY})
cdpr_test(test_motion_law unit unit/motion_law_test.cpp)
cdpr_test(test_bus_codec unit unit/bus_codec_test.cpp)
cdpr_test(test_robot_file unit unit/robot_file_test.cpp)
cdpr_test(test_canopen_files unit unit/canopen_files_test.cpp)
target_link_libraries(test_canopen_files PRIVATE cdpr::host_canopen)
cdpr_test(test_atomic_file unit unit/atomic_file_test.cpp)
target_link_libraries(test_atomic_file PRIVATE cdpr::host_io)
# The no-heap test links lib/ (and the loader, loopback bus and simulated drives) built with
# EIGEN_RUNTIME_NO_MALLOC and assertions on (lib's cdpr_core_nomalloc, host's cdpr_host_nomalloc), so
# Eigen aborts on any allocation inside the library.
add_executable(test_no_heap unit/no_heap_test.cpp)
target_include_directories(test_no_heap PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/support)
target_compile_definitions(test_no_heap PRIVATE CDPR_SOURCE_DIR="${PROJECT_SOURCE_DIR}" CDPR_SHARED_DIR="${CDPR_SHARED_DIR}")
target_compile_options(test_no_heap PRIVATE -UNDEBUG -O2)
target_link_libraries(test_no_heap PRIVATE cdpr_host_nomalloc GTest::gtest GTest::gtest_main)
gtest_discover_tests(test_no_heap PROPERTIES LABELS unit)
cdpr_test(test_experiments integration integration/experiments_test.cpp)
cdpr_test(test_paper_section6 integration integration/paper_section6_test.cpp)
cdpr_test(test_setpoint_generator integration integration/setpoint_generator_test.cpp)
cdpr_test(test_setpoint_stream integration integration/setpoint_stream_test.cpp)
cdpr_test(test_drive_master integration integration/drive_master_test.cpp)
target_link_libraries(test_drive_master PRIVATE cdpr::host_sim)
cdpr_test(test_drive_reactions integration integration/drive_reaction_test.cpp)
target_link_libraries(test_drive_reactions PRIVATE cdpr::host_sim)
cdpr_test(test_plant integration integration/plant_test.cpp)
target_link_libraries(test_plant PRIVATE cdpr::host_sim)
cdpr_test(test_elastic_tension integration integration/elastic_tension_test.cpp)
target_link_libraries(test_elastic_tension PRIVATE cdpr::host_sim)
cdpr_test(test_drive_torque integration integration/drive_torque_test.cpp)
target_link_libraries(test_drive_torque PRIVATE cdpr::host_sim)
cdpr_test(test_lcm integration integration/lcm_test.cpp)
target_link_libraries(test_lcm PRIVATE cdpr::host_sim cdpr::host_lcm)
cdpr_test(test_controller integration integration/controller_test.cpp)
target_link_libraries(test_controller PRIVATE cdpr::host_sim)
# The programs' loop directly (run_loop with a fake control loop and a simulated clock).
cdpr_test(test_runner integration integration/runner_test.cpp)
target_link_libraries(test_runner PRIVATE cdpr::host_app)
cdpr_test(test_winch_controller integration integration/winch_controller_test.cpp)
target_compile_definitions(test_winch_controller PRIVATE CDPR_WINCH_CONTROLLER="$<TARGET_FILE:winch-controller>"
                           CDPR_SIM="$<TARGET_FILE:cdpr-sim>")
add_dependencies(test_winch_controller winch-controller)
cdpr_test(test_sim_program integration integration/sim_program_test.cpp)
target_compile_definitions(test_sim_program PRIVATE CDPR_SIM="$<TARGET_FILE:cdpr-sim>"
                           CDPR_COMMAND="$<TARGET_FILE:cdpr-command>")
add_dependencies(test_sim_program cdpr-sim cdpr-command)
# --calibrate on the simulated robot (issue 21): needs the calibration (Ceres) in cdpr-sim.
if(TARGET cdpr::host_calibration)
  # Each mode's tension change against the plant released along it (the model's side of the MAC pairing).
  cdpr_test(test_mode_tensions unit unit/mode_tensions_test.cpp)
  target_link_libraries(test_mode_tensions PRIVATE cdpr::host_calibration cdpr::host_sim)
  cdpr_test(test_calibration integration integration/calibration_test.cpp)
  target_compile_definitions(test_calibration PRIVATE CDPR_SIM="$<TARGET_FILE:cdpr-sim>" CDPR_WINCH_CONTROLLER="$<TARGET_FILE:winch-controller>")
  target_link_libraries(test_calibration PRIVATE cdpr::host_config)
  add_dependencies(test_calibration cdpr-sim winch-controller)
endif()
cdpr_test(test_cli integration integration/cli_test.cpp)
# Issue 20: no tool loses or misreports a file; no bad file passes (the programs and the CLI as run).
cdpr_test(test_files integration integration/files_test.cpp)
target_link_libraries(test_files PRIVATE cdpr::host_estimation)
target_compile_definitions(test_files PRIVATE CDPR_CLI="$<TARGET_FILE:cdpr>" CDPR_SIM="$<TARGET_FILE:cdpr-sim>"
                           CDPR_WINCH_CONTROLLER="$<TARGET_FILE:winch-controller>"
                           CDPR_LCM_PYTHON="${CDPR_LCM_PYTHON_DIR}")
add_dependencies(test_files cdpr cdpr-sim winch-controller)
target_compile_definitions(test_cli PRIVATE CDPR_CLI="$<TARGET_FILE:cdpr>")
add_dependencies(test_cli cdpr)

# Issue 42: the stadium user's moves as printed, through cdpr-sim and winch-controller on the defaults.
cdpr_test(test_operator integration integration/operator_test.cpp)
target_compile_definitions(test_operator PRIVATE CDPR_CLI="$<TARGET_FILE:cdpr>" CDPR_SIM="$<TARGET_FILE:cdpr-sim>"
                           CDPR_WINCH_CONTROLLER="$<TARGET_FILE:winch-controller>")
add_dependencies(test_operator cdpr cdpr-sim winch-controller)

# Issue 36: every program's exit status against the one table (host/exit_code.hpp, docs/cli.md).
cdpr_test(test_exit_codes integration integration/exit_codes_test.cpp)
target_include_directories(test_exit_codes PRIVATE ${PROJECT_SOURCE_DIR}/host/include)
target_compile_definitions(test_exit_codes PRIVATE CDPR_CLI="$<TARGET_FILE:cdpr>" CDPR_SIM="$<TARGET_FILE:cdpr-sim>"
                           CDPR_WINCH_CONTROLLER="$<TARGET_FILE:winch-controller>" CDPR_DRIVES="$<TARGET_FILE:cdpr-drives>"
                           CDPR_COMMAND="$<TARGET_FILE:cdpr-command>")
add_dependencies(test_exit_codes cdpr cdpr-sim winch-controller cdpr-drives cdpr-command)

add_subdirectory(bench)

# LCM as people use it: between processes (a private network namespace), lcm-spy on Java 17 (a
# virtual display), the log converter.
add_test(NAME lcm_processes COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/lcm/processes_test.sh ${CMAKE_BINARY_DIR} ${PROJECT_SOURCE_DIR})
add_test(NAME lcm_spy COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/lcm/spy_test.sh ${CMAKE_BINARY_DIR} ${PROJECT_SOURCE_DIR})
add_test(NAME lcm_log_tool COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/lcm/log_tool_test.sh ${CMAKE_BINARY_DIR} ${PROJECT_SOURCE_DIR})
set_tests_properties(lcm_processes lcm_spy lcm_log_tool PROPERTIES LABELS lcm TIMEOUT 300)
# Foxglove (tools/foxglove, docs/foxglove.md), with the project venv's SDK: the bridge's pulley
# kinematics against the C++ ones, the main job's logs as MCAP read back against the LCM logs, the
# live bridge against cdpr-sim and winch-controller in a network namespace (its rates measured:
# run alone).
add_test(NAME foxglove_geometry COMMAND ${PROJECT_SOURCE_DIR}/.venv/bin/python
         ${CMAKE_CURRENT_SOURCE_DIR}/foxglove/geometry_test.py ${CMAKE_BINARY_DIR} ${PROJECT_SOURCE_DIR})
add_test(NAME foxglove_mcap COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/foxglove/mcap_test.sh ${CMAKE_BINARY_DIR} ${PROJECT_SOURCE_DIR})
add_test(NAME foxglove_live COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/foxglove/live_test.sh ${CMAKE_BINARY_DIR} ${PROJECT_SOURCE_DIR})
set_tests_properties(foxglove_geometry foxglove_mcap foxglove_live PROPERTIES LABELS lcm TIMEOUT 300)
set_tests_properties(foxglove_live PROPERTIES RUN_SERIAL TRUE)
# The README's walkthrough, run as written (docs label).
add_test(NAME readme_walkthrough COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/docs/readme_walkthrough_test.sh ${PROJECT_SOURCE_DIR} ${CMAKE_BINARY_DIR})
set_tests_properties(readme_walkthrough PROPERTIES LABELS integration TIMEOUT 300)

# lib/ cross-built for a Cortex-M7 with -fno-exceptions -fno-rtti: no heap, exception or I/O symbol.
add_test(NAME baremetal_build_check COMMAND ${PROJECT_SOURCE_DIR}/targets/baremetal/check.sh ${CMAKE_BINARY_DIR}/baremetal)
set_tests_properties(baremetal_build_check PROPERTIES LABELS baremetal TIMEOUT 900 RESOURCE_LOCK baremetal_tree)
# The paper's move on QEMU's Cortex-M7 board against the same program built natively (paper_move_host):
# identical frames, lengths within 1e-9 m (targets/baremetal/qemu_move_test.sh; skipped without qemu-system-arm).
add_executable(paper_move_host ${PROJECT_SOURCE_DIR}/targets/baremetal/paper_move.cpp
               ${PROJECT_SOURCE_DIR}/targets/baremetal/trace.cpp ${PROJECT_SOURCE_DIR}/targets/baremetal/board_host.cpp)
target_link_libraries(paper_move_host PRIVATE cdpr::core cdpr::host_sim)
add_test(NAME baremetal_qemu_move COMMAND ${PROJECT_SOURCE_DIR}/targets/baremetal/qemu_move_test.sh
         ${CMAKE_BINARY_DIR}/baremetal $<TARGET_FILE:paper_move_host> ${CMAKE_BINARY_DIR}/baremetal-qemu)
set_tests_properties(baremetal_qemu_move PROPERTIES LABELS baremetal TIMEOUT 900 SKIP_RETURN_CODE 77 DEPENDS baremetal_build_check
                     RESOURCE_LOCK baremetal_tree)

# An independent CANopen stack (python-canopen 2.4.1, in the project's .venv) reads the project's
# EDS and DCFs (natively), and talks to its programs on vcan0 (natively or in the VM).
add_test(NAME interop_files COMMAND ${PROJECT_SOURCE_DIR}/tools/interop/files-test.sh $<TARGET_FILE:cdpr>
         ${PROJECT_SOURCE_DIR} ${CMAKE_BINARY_DIR}/interop-files)
set_tests_properties(interop_files PROPERTIES LABELS interop TIMEOUT 120)
# python-canopen as the master of cdpr-drives (a), as the drives of winch-controller (b), and its
# classes decoding candump's capture of (b) (d); natively or in the VM (tools/vcan/run-in-vm.sh).
add_test(NAME interop_peers COMMAND ${PROJECT_SOURCE_DIR}/tools/interop/peers-test.sh ${CMAKE_BINARY_DIR}
         ${PROJECT_SOURCE_DIR} ${CMAKE_BINARY_DIR}/interop-peers)
# Alone, like vcan_drive_bus: the TCG VM needs the CPU a parallel test would take.
set_tests_properties(interop_peers PROPERTIES ENVIRONMENT CDPR_VM_KERNEL_CACHE=${CMAKE_BINARY_DIR}/vm-kernels LABELS "interop;vcan" TIMEOUT 600 RUN_SERIAL TRUE)

# CAN on a real kernel vcan0: natively where PF_CAN exists, otherwise inside a VM (tools/vcan).
# Linked statically so the VM's initramfs needs nothing but the binary.
add_executable(test_vcan vcan/vcan_test.cpp)
target_include_directories(test_vcan PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/support)
target_link_libraries(test_vcan PRIVATE cdpr::host_sim cdpr::core GTest::gtest GTest::gtest_main)
target_link_options(test_vcan PRIVATE -static)
# Then the host simulation over the same vcan0 (cdpr-sim --can vcan0).
add_test(NAME vcan_drive_bus COMMAND ${PROJECT_SOURCE_DIR}/tools/vcan/run-vcan-tests.sh $<TARGET_FILE:test_vcan>
         ${CMAKE_BINARY_DIR}/vcan-vm $<TARGET_FILE:cdpr-sim> ${PROJECT_SOURCE_DIR}/targets/robots/unibo-4cable.yaml)
# Alone: qemu under TCG needs the CPU that a parallel fuzzer would take.
set_tests_properties(vcan_drive_bus PROPERTIES LABELS vcan TIMEOUT 900 RUN_SERIAL TRUE)
# Issue 20: winch-controller SIGKILLed while it drives cdpr-drives on vcan0; every drive stops on its
# own with the configured reaction within its consumer time (candump's capture, the drives' reports).
# 20 Hz and a 0.5 m/s^2 quick-stop ramp: what the TCG VM on a loaded 2-core host keeps up with.
add_test(NAME vcan_kill_master COMMAND ${PROJECT_SOURCE_DIR}/tools/vcan/run-in-vm.sh ${CMAKE_BINARY_DIR}/vcan-kill
         python3 ${PROJECT_SOURCE_DIR}/tools/vcan/kill-master-test.py --drives $<TARGET_FILE:cdpr-drives>
         --controller $<TARGET_FILE:winch-controller> --robot ${PROJECT_SOURCE_DIR}/targets/robots/unibo-4cable.yaml
         --work ${CMAKE_BINARY_DIR}/vcan-kill/run --from 0.36 -0.82 -0.37 -0.35 0.51 0.12
         --to 0.56 -0.67 -0.37 -0.35 0.51 0.12)
set_tests_properties(vcan_kill_master PROPERTIES ENVIRONMENT CDPR_VM_KERNEL_CACHE=${CMAKE_BINARY_DIR}/vm-kernels LABELS vcan TIMEOUT 600 RUN_SERIAL TRUE)

# Issue 20: winch-controller before its CAN interface exists: retried, said, exit 3 when it never
# comes; operational when it comes up after 1.2 s (vcan interfaces created in the VM, or natively).
add_test(NAME vcan_can_transient COMMAND ${PROJECT_SOURCE_DIR}/tools/vcan/can-transient-test.sh ${CMAKE_BINARY_DIR}
         ${PROJECT_SOURCE_DIR})
set_tests_properties(vcan_can_transient PROPERTIES ENVIRONMENT CDPR_VM_KERNEL_CACHE=${CMAKE_BINARY_DIR}/vm-kernels LABELS vcan TIMEOUT 600 RUN_SERIAL TRUE)

# Bounded-time fuzzing of the CANopen decoders and the master (libFuzzer, ASan, UBSan).
add_test(NAME fuzz_bus_decoders COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/fuzz/run-fuzz.sh ${PROJECT_SOURCE_DIR}
         ${CMAKE_BINARY_DIR}/fuzz 60 bus_decoders)
# The robot-file loader (seeded with the bad robot files) and the LCM COMMAND decoder.
add_test(NAME fuzz_robot_file COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/fuzz/run-fuzz.sh ${PROJECT_SOURCE_DIR}
         ${CMAKE_BINARY_DIR}/fuzz-robot-file 180 robot_file)
add_test(NAME fuzz_lcm_command COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/fuzz/run-fuzz.sh ${PROJECT_SOURCE_DIR}
         ${CMAKE_BINARY_DIR}/fuzz-lcm-command 30 lcm_command ${CMAKE_BINARY_DIR})
set_tests_properties(fuzz_bus_decoders fuzz_robot_file fuzz_lcm_command PROPERTIES LABELS fuzz TIMEOUT 600)

# Frequency estimation (synthetic records) and free-oscillation experiments on the plant (Section V).
cdpr_test(test_estimation unit unit/estimation_test.cpp)
target_link_libraries(test_estimation PRIVATE cdpr::host_estimation)
cdpr_test(test_mocap_export unit unit/mocap_export_test.cpp)
target_link_libraries(test_mocap_export PRIVATE cdpr::host_estimation)
cdpr_test(test_free_decays integration integration/free_decays_test.cpp integration/pushed_oscillation_test.cpp)
target_link_libraries(test_free_decays PRIVATE cdpr::host_estimation)
cdpr_test(test_free_oscillation integration integration/free_oscillation_test.cpp)
target_link_libraries(test_free_oscillation PRIVATE cdpr::host_estimation)
# The audit log of commands (issue 41).
cdpr_test(test_audit_log unit unit/audit_log_test.cpp)
target_link_libraries(test_audit_log PRIVATE cdpr::host_lcm)
cdpr_test(test_command_answer unit unit/command_answer_test.cpp)
target_link_libraries(test_command_answer PRIVATE cdpr::host_lcm)
# Crafted files refused before they cost more than their caps (issue 41).
cdpr_test(test_crafted_files unit unit/crafted_files_test.cpp)
target_link_libraries(test_crafted_files PRIVATE cdpr::host_canopen cdpr::host_identification)
cdpr_test(test_identification integration integration/identification_test.cpp)
target_link_libraries(test_identification PRIVATE cdpr::host_identification cdpr::host_estimation)
cdpr_test(test_nested_cross_validation integration integration/nested_cross_validation_test.cpp)
target_link_libraries(test_nested_cross_validation PRIVATE cdpr::host_identification)

# The package as people install it: install tree, examples against it, the .deb, option combinations
# (alone: it builds three more trees).
add_test(NAME packaging COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/packaging/package_test.sh ${CMAKE_BINARY_DIR} ${PROJECT_SOURCE_DIR})
set_tests_properties(packaging PROPERTIES LABELS packaging TIMEOUT 2400 RUN_SERIAL TRUE)
# The service as installed: its systemd-analyze exposure (<= 3.0), the postinst (the cdpr user, the rights
# on /etc/cdpr), winch-controller as that user without capabilities (77: skipped, said why).
add_test(NAME service_unit COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/packaging/service_unit_test.sh ${CMAKE_BINARY_DIR} ${PROJECT_SOURCE_DIR})
set_tests_properties(service_unit PROPERTIES LABELS packaging TIMEOUT 120 SKIP_RETURN_CODE 77)
# Real time as the unit grants it: an unprivileged user without capabilities, only LimitRTPRIO and
# LimitMEMLOCK, gets SCHED_FIFO for the control thread alone (in the VM where root cannot raise the limit).
add_test(NAME realtime_limits COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/packaging/realtime_limits_test.sh ${CMAKE_BINARY_DIR}
         ${PROJECT_SOURCE_DIR})
set_tests_properties(realtime_limits PROPERTIES ENVIRONMENT CDPR_VM_KERNEL_CACHE=${CMAKE_BINARY_DIR}/vm-kernels LABELS packaging TIMEOUT 600 RUN_SERIAL TRUE)
# Wherever the checkout lives: the tests that run a program as another user pass with the source and
# the build tree under a 0700 directory (root's home directory), and no other test switches user.
add_test(NAME private_checkout COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/packaging/private_checkout_test.sh ${CMAKE_BINARY_DIR}
         ${PROJECT_SOURCE_DIR})
set_tests_properties(private_checkout PROPERTIES ENVIRONMENT CDPR_VM_KERNEL_CACHE=${CMAKE_BINARY_DIR}/vm-kernels LABELS packaging TIMEOUT 900
                     RUN_SERIAL TRUE SKIP_RETURN_CODE 77)
# The tree's rules (pipelines, function length, module includes): tests/rules.
add_subdirectory(rules)
add_test(NAME format_check COMMAND ${PROJECT_SOURCE_DIR}/tools/scripts/format-check.sh)
set_tests_properties(format_check PROPERTIES LABELS format)

# Authenticated commands: key files and every check of the verifier (host/auth).
cdpr_test(test_command_auth unit unit/command_auth_test.cpp)
target_link_libraries(test_command_auth PRIVATE cdpr::host_auth)
cdpr_test(test_command_bounds unit integration/command_bounds_test.cpp)
target_link_libraries(test_command_bounds PRIVATE cdpr::host_lcm)
cdpr_test(test_command_listener integration integration/command_listener_test.cpp)
target_link_libraries(test_command_listener PRIVATE cdpr::host_lcm cdpr::host_sim)
# The attacks of issue 19 between processes: a private namespace and a LAN peer over a veth pair.
find_package(CLI11 REQUIRED)
add_executable(command_probe lcm/command_probe.cpp)
target_link_libraries(command_probe PRIVATE cdpr::host_auth cdpr::lcm_types CLI11::CLI11)
add_test(NAME lcm_command_security COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/lcm/command_security_test.sh ${CMAKE_BINARY_DIR} ${PROJECT_SOURCE_DIR})
set_tests_properties(lcm_command_security PROPERTIES LABELS lcm TIMEOUT 300)
# Commands under attack (issue 41): stale, fake and relayed nonces, two robots sharing a key, a replayed answer.
add_test(NAME lcm_command_attacks COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/lcm/command_attacks_test.sh ${CMAKE_BINARY_DIR} ${PROJECT_SOURCE_DIR})
set_tests_properties(lcm_command_attacks PROPERTIES LABELS lcm TIMEOUT 300)

# The internal dynamics as zero dynamics of the controlled point (issue 24): the user's camera rig,
# the point chosen instead of P, the static invariance under a move of P; and the property test of
# the generator against the plant over seeded random robots.
cdpr_test(test_zero_dynamics integration integration/zero_dynamics_test.cpp)
target_compile_definitions(test_zero_dynamics PRIVATE CDPR_CLI="$<TARGET_FILE:cdpr>")
add_dependencies(test_zero_dynamics cdpr)
cdpr_test(test_internal_dynamics_property integration integration/internal_dynamics_property_test.cpp)
target_link_libraries(test_internal_dynamics_property PRIVATE cdpr::host_sim)
# Restart semantics (issue 20): the drives wait for an authenticated ENABLE after every start; exit 0 on
# a commanded shutdown, 1 after a fault, 2 bad configuration, 3 transient (the network not up).
add_test(NAME lcm_restart COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/lcm/restart_test.sh ${CMAKE_BINARY_DIR} ${PROJECT_SOURCE_DIR})
set_tests_properties(lcm_restart PROPERTIES LABELS lcm TIMEOUT 300)
# Only the control thread is SCHED_FIFO; a stdout nobody reads never stalls the cycle (issue 20).
add_test(NAME lcm_blocked_stdout COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/lcm/blocked_stdout_test.sh ${CMAKE_BINARY_DIR} ${PROJECT_SOURCE_DIR})
set_tests_properties(lcm_blocked_stdout PROPERTIES LABELS lcm TIMEOUT 120)
# Issue 40's fault table in the VM (tests/vcan/bus_faults.cmake): off until its rows pass in the TCG VM on
# the CI machine (on a host loaded to 19 the VM stalled the master into heartbeat faults before any injection).
option(CDPR_BUS_FAULT_TESTS "the fault table's rows as vcan tests (one VM boot)" OFF)
if(CDPR_BUS_FAULT_TESTS)
  include(vcan/bus_faults.cmake)
endif()
