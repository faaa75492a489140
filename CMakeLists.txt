cmake_minimum_required(VERSION 3.20)
project(cdpr_uacdpr VERSION 0.1.0 LANGUAGES CXX
        DESCRIPTION "Controller library for underactuated cable-driven parallel robots")

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "" FORCE)
endif()

# Independent options; those that need another are off without it (with a message).
include(CMakeDependentOption)
option(CDPR_BUILD_HOST "Build host/ (Linux: robot files, CAN, LCM, simulation, estimation, identification) and targets/" ON)
# winch-controller and cdpr-sim need neither Ceres nor a JDK: these three are their own options.
cmake_dependent_option(CDPR_BUILD_ESTIMATION "Build host/estimation (frequencies from records; Ceres)" ON "CDPR_BUILD_HOST" OFF)
cmake_dependent_option(CDPR_BUILD_IDENTIFICATION "Build host/identification (parameters from experiments; Ceres)" ON
                       "CDPR_BUILD_HOST" OFF)
cmake_dependent_option(CDPR_BUILD_JAVA "Build the LCM types jar for lcm-spy (a JDK)" ON "CDPR_BUILD_HOST" OFF)
cmake_dependent_option(CDPR_BUILD_TOOLS "Build tools/ (the cdpr CLI, cdpr-command)" ON
                       "CDPR_BUILD_HOST;CDPR_BUILD_ESTIMATION;CDPR_BUILD_IDENTIFICATION" OFF)
cmake_dependent_option(CDPR_BUILD_TESTS "Build tests/ (GoogleTest, benchmarks; they drive the tools and programs)" ON
                       "CDPR_BUILD_HOST;CDPR_BUILD_TOOLS" OFF)
option(CDPR_BUILD_EXAMPLES "Build examples/ in this tree (CI also builds them against the installed package)" OFF)
option(CDPR_WERROR "Warnings are errors" ON)
foreach(o ESTIMATION IDENTIFICATION JAVA TOOLS TESTS)
  if(NOT CDPR_BUILD_${o} AND NOT CDPR_BUILD_HOST)
    message(STATUS "cdpr: CDPR_BUILD_${o} is off (it needs CDPR_BUILD_HOST)")
  endif()
endforeach()
if(CDPR_BUILD_HOST AND NOT CDPR_BUILD_TOOLS)
  message(STATUS "cdpr: CDPR_BUILD_TOOLS is off (it needs CDPR_BUILD_ESTIMATION and CDPR_BUILD_IDENTIFICATION)")
endif()

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
add_subdirectory(lib)
if(CDPR_BUILD_HOST)
  add_subdirectory(host)
  add_subdirectory(targets/winch-controller)
  add_subdirectory(targets/host-sim)
  add_subdirectory(targets/cdpr-drives)
endif()
if(CDPR_BUILD_TOOLS)
  add_subdirectory(tools)
endif()
if(CDPR_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(CDPR_BUILD_EXAMPLES)
  add_subdirectory(examples)
endif()

include(cmake/install.cmake)
