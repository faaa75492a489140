# The bare-metal build check: lib/ for a Cortex-M7 (-fno-exceptions -fno-rtti, Eigen without heap),
# linked into a program that runs IK, the equilibrium from lengths and the modal analysis.
# Configure with -DCMAKE_TOOLCHAIN_FILE=cortex-m7.cmake; check.sh does it all and checks the symbols.
cmake_minimum_required(VERSION 3.20)
project(cdpr_baremetal CXX)
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_BUILD_TYPE Release)

# Eigen is header-only: the host's headers serve the target. Configuration for no heap:
#  - EIGEN_NO_MALLOC: any heap allocation by Eigen is an error;
#  - EIGEN_ALLOCA + an unlimited EIGEN_STACK_ALLOCATION_LIMIT: Eigen's small kernel workspaces
#    (triangular solves, products) live on the stack with no heap fallback branch. Every size is
#    bounded by the capacities of capacity.hpp (at most 11 x 11), so the stack use is bounded too.
add_library(Eigen3::Eigen INTERFACE IMPORTED)
set_target_properties(Eigen3::Eigen PROPERTIES INTERFACE_INCLUDE_DIRECTORIES /usr/include/eigen3
                      INTERFACE_COMPILE_DEFINITIONS
                      "EIGEN_NO_MALLOC;EIGEN_NO_IO;NDEBUG;EIGEN_ALLOCA=__builtin_alloca;EIGEN_STACK_ALLOCATION_LIMIT=0xFFFFFFFFu")

add_subdirectory(../../lib lib)
# arm-none-eabi-gcc 12 reports a false -Wmaybe-uninitialized inside Eigen's rcond estimator once inlined.
target_compile_options(cdpr_core PRIVATE -fstack-usage -Wno-maybe-uninitialized)

add_executable(cdpr_baremetal.elf main.cpp startup.cpp)
target_link_libraries(cdpr_baremetal.elf PRIVATE cdpr::core)
target_compile_options(cdpr_baremetal.elf PRIVATE -Wall -Wextra -Werror -fstack-usage)
target_link_options(cdpr_baremetal.elf PRIVATE -T${CMAKE_CURRENT_SOURCE_DIR}/cortex-m7.ld -Wl,-Map=cdpr_baremetal.map)

# The paper's move on the emulated MPS2 AN500 (QEMU's Cortex-M7 board, qemu_move_test.sh): paper_move.cpp,
# the program the host build compiles natively too, with the board's semihosting, SysTick and painted
# stack, and host/sim's simulated drives (fixed-size and heap-free: the same drive model as the host's).
add_executable(cdpr_paper_move_mps2.elf paper_move.cpp trace.cpp board_mps2.cpp startup_mps2.cpp
               ../../host/sim/virtual_drive.cpp ../../host/sim/virtual_drive_objects.cpp)
target_include_directories(cdpr_paper_move_mps2.elf PRIVATE ../../host/include)
target_link_libraries(cdpr_paper_move_mps2.elf PRIVATE cdpr::core)
target_compile_options(cdpr_paper_move_mps2.elf PRIVATE -Wall -Wextra -Werror -fstack-usage)
target_link_options(cdpr_paper_move_mps2.elf PRIVATE -T${CMAKE_CURRENT_SOURCE_DIR}/mps2-an500.ld
                    -Wl,-Map=cdpr_paper_move_mps2.map)
