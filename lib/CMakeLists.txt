# The firmware core: C++17, Eigen only, no heap, no exceptions, no I/O.
# Also built stand-alone by targets/baremetal for a Cortex-M7.
cmake_minimum_required(VERSION 3.20)
if(NOT TARGET Eigen3::Eigen)
  find_package(Eigen3 3.4 REQUIRED NO_MODULE)
endif()

set(CDPR_CORE_SOURCES
  ${CMAKE_CURRENT_SOURCE_DIR}/src/status.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/src/robot_validation.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/src/coordinate_split.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/src/modal_analysis.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/src/equilibrium_analysis.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/src/path_frequencies.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/src/hanging_guess.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/src/trapezoidal_law.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/src/input_shaper.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/src/band_shaper.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/src/shaped_law.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/src/internal_dynamics.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/src/cable_elasticity.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/src/setpoint_generator.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/src/planner.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/src/canopen.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/src/cia402.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/src/winch_map.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/src/bus_load.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/src/drive_master.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/src/control/step_supervisor.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/src/control/move_check.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/src/control/winch_controller.cpp
  CACHE INTERNAL "lib/ sources, also compiled by the no-heap test and the bare-metal check")
add_library(cdpr_core STATIC ${CDPR_CORE_SOURCES})
add_library(cdpr::core ALIAS cdpr_core)
target_include_directories(cdpr_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(cdpr_core PUBLIC Eigen3::Eigen)
target_compile_features(cdpr_core PUBLIC cxx_std_17)
# Warnings are errors in the firmware; exceptions and RTTI are off as on the target.
target_compile_options(cdpr_core PRIVATE -Wall -Wextra -Wpedantic -Wshadow -Wconversion -Wno-sign-conversion
                                         -Werror -fno-exceptions -fno-rtti
                                         -Wno-maybe-uninitialized)  # GCC 12 false positives inside Eigen
