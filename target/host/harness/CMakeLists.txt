# The WCET harness for one bundle's generated code (docs/wcet.md), a
# standalone project that `jezero wcet` configures at run time:
#   host (no toolchain file): wcet_timing, the executive replaying recorded
#     inputs pinned, SCHED_FIFO, memory locked (timing_main.cpp), and
#     wcet_bench, each generated network's batch-1 latency (bench_main.cpp);
#   a Cortex-M toolchain file of cmake/toolchains/: wcet_mcu.elf on QEMU's
#     MPS2 images (mcu_main.cpp), its .run file with the -icount command.
# Flight sources (generated code and target/executive.cpp) are compiled
# with the flight flags and -fstack-usage into jezero_wcet_flight.
cmake_minimum_required(VERSION 3.25)
project(jezero_wcet_harness LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)

set(JEZERO_ROOT "" CACHE PATH "The Jezero source tree")
set(JEZERO_GENERATED_DIR "" CACHE PATH "Folder written by jezero codegen")
set(JEZERO_MCU_INPUTS_DIR "" CACHE PATH "Folder with mcu_inputs.hpp (bare-metal builds)")
set(JEZERO_WCET_OPT "O2" CACHE STRING "Optimisation level of the flight code")
set(JEZERO_QEMU_ICOUNT_SHIFT 6 CACHE STRING "qemu -icount shift (2^shift ns per instruction)")
if(NOT EXISTS "${JEZERO_ROOT}/target/executive.hpp" OR NOT EXISTS "${JEZERO_GENERATED_DIR}/jezero_flight.hpp")
  message(FATAL_ERROR "JEZERO_ROOT (${JEZERO_ROOT}) or JEZERO_GENERATED_DIR (${JEZERO_GENERATED_DIR}) is wrong")
endif()

file(GLOB generated_sources ${JEZERO_GENERATED_DIR}/jezero_*.cpp)
set(flight_flags -${JEZERO_WCET_OPT} -fno-exceptions -fno-rtti -Wall -Wextra -Werror -pedantic
    -Wconversion -Wsign-conversion -Wshadow -fstack-usage -fcallgraph-info=su)
add_library(jezero_wcet_flight STATIC ${generated_sources} ${JEZERO_ROOT}/target/executive.cpp)
target_include_directories(jezero_wcet_flight PUBLIC ${JEZERO_GENERATED_DIR} ${JEZERO_ROOT})
target_compile_options(jezero_wcet_flight PRIVATE ${flight_flags})
set(here ${CMAKE_CURRENT_SOURCE_DIR})

if(JEZERO_CROSS_PLATFORM STREQUAL "mps2")
  if(NOT EXISTS "${JEZERO_MCU_INPUTS_DIR}/mcu_inputs.hpp")
    message(FATAL_ERROR "JEZERO_MCU_INPUTS_DIR (${JEZERO_MCU_INPUTS_DIR}) has no mcu_inputs.hpp")
  endif()
  set(bm ${JEZERO_ROOT}/tests/cross/baremetal)
  add_executable(wcet_mcu mcu_main.cpp ${bm}/startup.cpp ${bm}/semihost.cpp)
  target_include_directories(wcet_mcu PRIVATE ${JEZERO_MCU_INPUTS_DIR})
  target_compile_options(wcet_mcu PRIVATE ${flight_flags})
  target_link_libraries(wcet_mcu PRIVATE jezero_wcet_flight)
  # tests/cross's map with the constants in PSRAM (weights at the shipped
  # widths exceed the 4 MiB of SSRAM1).
  if(JEZERO_QEMU_MACHINE STREQUAL "mps2-an500")
    set(JEZERO_PSRAM_ORIGIN 0x60000000)
  else()
    set(JEZERO_PSRAM_ORIGIN 0x21000000)
  endif()
  configure_file(${here}/mps2_psram.ld.in ${CMAKE_CURRENT_BINARY_DIR}/mps2_psram.ld @ONLY)
  set(ld ${CMAKE_CURRENT_BINARY_DIR}/mps2_psram.ld)
  target_link_options(wcet_mcu PRIVATE -T${ld} -Wl,-Map=wcet_mcu.map)
  set_target_properties(wcet_mcu PROPERTIES LINK_DEPENDS ${ld} SUFFIX .elf)
  # The emulator of the toolchain file with -icount inserted before -kernel.
  set(emu ${CMAKE_CROSSCOMPILING_EMULATOR})
  list(FIND emu -kernel at)
  list(INSERT emu ${at} -icount shift=${JEZERO_QEMU_ICOUNT_SHIFT},align=off,sleep=off)
  set(cmd ${emu} $<TARGET_FILE:wcet_mcu>)
  list(JOIN cmd "\n" cmd_lines)
  file(GENERATE OUTPUT ${CMAKE_CURRENT_BINARY_DIR}/wcet_mcu.run CONTENT "${cmd_lines}\n")
else()
  find_package(Threads REQUIRED)
  find_package(nlohmann_json REQUIRED)
  add_executable(wcet_timing timing_main.cpp realtime.cpp)
  target_compile_options(wcet_timing PRIVATE -O2 -Wall -Wextra -Werror)
  target_link_libraries(wcet_timing PRIVATE jezero_wcet_flight Threads::Threads nlohmann_json::nlohmann_json)
  # jezero bench infer: batch-1 latency of each generated network.
  add_executable(wcet_bench bench_main.cpp realtime.cpp)
  target_compile_options(wcet_bench PRIVATE -O2 -Wall -Wextra -Werror)
  target_link_libraries(wcet_bench PRIVATE jezero_wcet_flight nlohmann_json::nlohmann_json)
endif()
