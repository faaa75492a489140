add_executable(winch-controller main.cpp winch_program.cpp)
target_link_libraries(winch-controller PRIVATE cdpr::host_app)
target_compile_options(winch-controller PRIVATE -Wall -Wextra $<$<BOOL:${CDPR_WERROR}>:-Werror>)
