find_package(yaml-cpp REQUIRED)
add_library(cdpr_host_config STATIC config/robot_file.cpp)
add_library(cdpr::host_config ALIAS cdpr_host_config)
target_include_directories(cdpr_host_config PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(cdpr_host_config PUBLIC cdpr::core PRIVATE yaml-cpp)
target_compile_options(cdpr_host_config PRIVATE -Wall -Wextra -Werror)

# The simulated robot: the 6-DoF plant on elastic cables.
add_library(cdpr_host_sim STATIC sim/plant.cpp)
add_library(cdpr::host_sim ALIAS cdpr_host_sim)
target_include_directories(cdpr_host_sim PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(cdpr_host_sim PUBLIC cdpr::core)
target_compile_options(cdpr_host_sim PRIVATE -Wall -Wextra -Werror)

# CAN ports (loopback; SocketCAN where the kernel has it) and the simulated drives.
add_library(cdpr_host_bus STATIC can/loopback_bus.cpp can/socketcan_port.cpp sim/virtual_drive.cpp sim/drive_simulator.cpp
            control/event_text.cpp)
add_library(cdpr::host_bus ALIAS cdpr_host_bus)
target_include_directories(cdpr_host_bus PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(cdpr_host_bus PUBLIC cdpr::core)
target_compile_options(cdpr_host_bus PRIVATE -Wall -Wextra -Werror)

find_package(Threads REQUIRED)
add_subdirectory(lcm)

# Frequency estimation from oscillation records (the paper's FFT pipeline; matrix pencil + Ceres)
# and free-oscillation experiments on the plant. Never in the cycle.
find_package(Ceres 2.1 REQUIRED)
find_package(fmt REQUIRED)
add_library(cdpr_host_estimation STATIC estimation/oscillation_record.cpp estimation/fft_estimator.cpp
            estimation/damped_sinusoid_fit.cpp estimation/pencil_estimator.cpp estimation/mode_pairing.cpp
            estimation/free_oscillation.cpp estimation/oscillation_campaign.cpp)
add_library(cdpr::host_estimation ALIAS cdpr_host_estimation)
target_include_directories(cdpr_host_estimation PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(cdpr_host_estimation PUBLIC cdpr::core cdpr::host_sim Ceres::ceres PRIVATE fmt::fmt)
target_compile_options(cdpr_host_estimation PRIVATE -Wall -Wextra -Werror)

# Parameter identification from measured lengths and frequencies (Ceres, Jets through lib's model).
find_package(nlohmann_json 3 REQUIRED)
add_library(cdpr_host_identification STATIC identification/experiment_rows.cpp identification/parameters.cpp
            identification/row_model.cpp identification/identification.cpp)
add_library(cdpr::host_identification ALIAS cdpr_host_identification)
target_include_directories(cdpr_host_identification PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(cdpr_host_identification PUBLIC cdpr::core Ceres::ceres PRIVATE fmt::fmt nlohmann_json::nlohmann_json)
target_compile_options(cdpr_host_identification PRIVATE -Wall -Wextra -Werror)
