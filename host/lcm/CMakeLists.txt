# The LCM message types (host/lcm/types/*.lcm, package cdpr), generated at build time for C++ (the
# programs), Java (a types jar for lcm-spy) and Python (the log tools): no hand-run scripts. Debian's
# lcm-gen 1.3.1 is found by full path (pip's lcm package puts its own 1.5 first on PATH).
find_package(PkgConfig REQUIRED)
pkg_check_modules(LCM REQUIRED IMPORTED_TARGET lcm)
find_program(CDPR_LCM_GEN lcm-gen PATHS /usr/bin NO_DEFAULT_PATH REQUIRED)

set(CDPR_LCM_TYPES setpoint_t drives_t plant_t modal_t plan_t event_t bus_t command_t nonce_t)
set(gen ${CMAKE_CURRENT_BINARY_DIR}/gen)
set(lcm_files "")
set(cpp_headers "")
set(java_sources "")
set(python_sources ${gen}/python/cdpr/__init__.py)
foreach(t ${CDPR_LCM_TYPES})
  list(APPEND lcm_files ${CMAKE_CURRENT_SOURCE_DIR}/types/${t}.lcm)
  list(APPEND cpp_headers ${gen}/cpp/cdpr/${t}.hpp)
  list(APPEND java_sources ${gen}/java/cdpr/${t}.java)
  list(APPEND python_sources ${gen}/python/cdpr/${t}.py)
endforeach()
add_custom_command(
  OUTPUT ${cpp_headers} ${java_sources} ${python_sources}
  COMMAND ${CMAKE_COMMAND} -E make_directory ${gen}/cpp ${gen}/java ${gen}/python
  COMMAND ${CDPR_LCM_GEN} -x --cpp-std c++11 --cpp-hpath ${gen}/cpp ${lcm_files}
  COMMAND ${CDPR_LCM_GEN} -j --jpath ${gen}/java ${lcm_files}
  COMMAND ${CDPR_LCM_GEN} -p --ppath ${gen}/python ${lcm_files}
  DEPENDS ${lcm_files}
  COMMENT "lcm-gen: C++, Java and Python for the cdpr LCM types"
  VERBATIM)
add_custom_target(cdpr_lcm_generate DEPENDS ${cpp_headers} ${java_sources} ${python_sources})

# C++: the generated headers and liblcm.
add_library(cdpr_lcm_types INTERFACE)
add_library(cdpr::lcm_types ALIAS cdpr_lcm_types)
target_include_directories(cdpr_lcm_types INTERFACE $<BUILD_INTERFACE:${gen}/cpp> $<INSTALL_INTERFACE:include>)
set_target_properties(cdpr_lcm_types PROPERTIES EXPORT_NAME lcm_types)
target_link_libraries(cdpr_lcm_types INTERFACE PkgConfig::LCM)
add_dependencies(cdpr_lcm_types cdpr_lcm_generate)
set(CDPR_LCM_HEADERS ${cpp_headers} CACHE INTERNAL "the generated C++ headers (installed)")
set(CDPR_LCM_PYTHON_DIR ${gen}/python CACHE INTERNAL "the generated Python types (log tools)")

# Java: the types jar for lcm-spy, against Debian's lcm.jar (needs a JDK; CDPR_BUILD_JAVA).
if(CDPR_BUILD_JAVA)
  find_package(Java 11 REQUIRED COMPONENTS Development)
  include(UseJava)
  # With lcm-spy's signature check (tools/lcm/spy: a SpyPlugin, found on the class path).
  add_jar(cdpr_lcm_types_jar SOURCES ${java_sources} ${PROJECT_SOURCE_DIR}/tools/lcm/spy/cdpr/spy/SignaturePlugin.java
          INCLUDE_JARS /usr/share/java/lcm.jar OUTPUT_NAME cdpr-lcm-types)
  add_dependencies(cdpr_lcm_types_jar cdpr_lcm_generate)
  get_target_property(CDPR_LCM_JAR cdpr_lcm_types_jar JAR_FILE)
  set(CDPR_LCM_JAR ${CDPR_LCM_JAR} CACHE INTERNAL "the types jar for lcm-spy")
endif()

# The telemetry bridge: records from the control thread through a lock-free ring to a publisher
# thread (LCM and/or its own log), commands from LCM to the control thread, and the observer that
# turns a control loop's plain samples into both.
cdpr_host_library(lcm SOURCES telemetry.cpp telemetry_publisher.cpp telemetry_files.cpp modal_message.cpp command_decode.cpp command_listener.cpp command_keys.cpp command_planner.cpp lcm_observer.cpp audit_log.cpp
                  PUBLIC cdpr::lcm_types cdpr::host_config cdpr::host_control cdpr::host_auth cdpr::host_io Threads::Threads)
