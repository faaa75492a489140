find_package(CLI11 REQUIRED)
add_executable(winch-controller main.cpp)
target_link_libraries(winch-controller PRIVATE cdpr::core cdpr::host_config cdpr::host_bus cdpr::host_sim cdpr::host_lcm CLI11::CLI11)
target_compile_options(winch-controller PRIVATE -Wall -Wextra $<$<BOOL:${CDPR_WERROR}>:-Werror>)
