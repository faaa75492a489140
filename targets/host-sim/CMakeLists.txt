find_package(nlohmann_json 3 REQUIRED)
add_executable(cdpr-sim main.cpp sim_program.cpp)
target_link_libraries(cdpr-sim PRIVATE cdpr::host_app cdpr::host_simulation nlohmann_json::nlohmann_json)
target_compile_options(cdpr-sim PRIVATE -Wall -Wextra $<$<BOOL:${CDPR_WERROR}>:-Werror>)
