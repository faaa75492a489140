find_package(CLI11 REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
add_executable(cdpr-sim main.cpp)
target_link_libraries(cdpr-sim PRIVATE cdpr::core cdpr::host_config cdpr::host_bus cdpr::host_sim cdpr::host_lcm cdpr::host_simulation
                      CLI11::CLI11 nlohmann_json::nlohmann_json)
target_compile_options(cdpr-sim PRIVATE -Wall -Wextra $<$<BOOL:${CDPR_WERROR}>:-Werror>)
