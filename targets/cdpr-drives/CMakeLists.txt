find_package(CLI11 REQUIRED)
add_executable(cdpr-drives main.cpp)
target_link_libraries(cdpr-drives PRIVATE cdpr::core cdpr::host_config cdpr::host_sim CLI11::CLI11)
target_compile_options(cdpr-drives PRIVATE -Wall -Wextra $<$<BOOL:${CDPR_WERROR}>:-Werror>)
