find_package(CLI11 REQUIRED)
find_package(fmt REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(Threads REQUIRED)

add_executable(cdpr
  cdpr/main.cpp
  cdpr/cli_common.cpp
  cdpr/freq_command.cpp
  cdpr/path_command.cpp
  cdpr/plan_command.cpp
  cdpr/shaper_command.cpp
  cdpr/workspace_command.cpp
  cdpr/tune_command.cpp
  cdpr/estimate_command.cpp
  cdpr/ident_command.cpp
  cdpr/check_command.cpp
  cdpr/keygen_command.cpp
  cdpr/dcf_command.cpp
)
target_link_libraries(cdpr PRIVATE cdpr::core cdpr::host_io cdpr::host_config cdpr::host_auth cdpr::host_estimation cdpr::host_identification cdpr::host_canopen CLI11::CLI11 fmt::fmt nlohmann_json::nlohmann_json Threads::Threads)
target_compile_options(cdpr PRIVATE -Wall -Wextra $<$<BOOL:${CDPR_WERROR}>:-Werror>)

add_subdirectory(lcm)

# The bus fault injector between two SocketCAN interfaces (tests/vcan, issue 40): a test tool, not installed.
add_executable(cdpr-bus-faults vcan/bus_faults.cpp)
target_link_libraries(cdpr-bus-faults PRIVATE cdpr::host_sim cdpr::core CLI11::CLI11)
target_compile_options(cdpr-bus-faults PRIVATE -Wall -Wextra $<$<BOOL:${CDPR_WERROR}>:-Werror>)
