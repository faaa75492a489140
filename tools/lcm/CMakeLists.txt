# People's LCM tools: a command sender, the lcm-spy launcher (tools/lcm/lcm-spy.sh) and the log
# converter (tools/lcm/lcm_log.py).
find_package(CLI11 REQUIRED)
add_executable(cdpr-command cdpr_command.cpp)
target_link_libraries(cdpr-command PRIVATE cdpr::lcm_types cdpr::host_auth CLI11::CLI11)
target_compile_options(cdpr-command PRIVATE -Wall -Wextra $<$<BOOL:${CDPR_WERROR}>:-Werror>)
