# The bit-exactness program for one target, configured with one of the
# toolchain files in cmake/toolchains/ (tests/cross/CMakeLists.txt runs it
# as an ExternalProject per target; docs/cross-targets.md runs it by hand).
# One executable per optimisation level; next to each, a .run file with the
# command that runs it (the toolchain's emulator, then the program), which
# tests/cross/check.sh executes.
cmake_minimum_required(VERSION 3.25)
project(jezero_cross LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)

set(JEZERO_ROOT "" CACHE PATH "The Jezero source tree")
set(JEZERO_CROSS_VECTORS_DIR "" CACHE PATH "Folder with cross_vectors.hpp (tests/cross/make_vectors)")
set(JEZERO_CROSS_OPTS "O0,O2,Os" CACHE STRING "Optimisation levels, comma-separated")
if(NOT EXISTS "${JEZERO_ROOT}/target/fixed.hpp" OR NOT EXISTS "${JEZERO_CROSS_VECTORS_DIR}/cross_vectors.hpp")
  message(FATAL_ERROR "JEZERO_ROOT (${JEZERO_ROOT}) or JEZERO_CROSS_VECTORS_DIR (${JEZERO_CROSS_VECTORS_DIR}) is wrong")
endif()
if(NOT JEZERO_CROSS_PLATFORM)
  message(FATAL_ERROR "configure with a toolchain file from cmake/toolchains/")
endif()

set(golden ${JEZERO_ROOT}/tests/codegen/golden/tiny-random)
set(cross ${JEZERO_ROOT}/tests/cross)
set(flight_sources ${golden}/jezero_agent1.cpp ${golden}/jezero_agent2.cpp
    ${golden}/jezero_agent3.cpp ${golden}/jezero_detector.cpp ${golden}/jezero_flight.cpp
    ${golden}/jezero_tables.cpp)
set(sources ${cross}/bitexact_main.cpp)
if(JEZERO_CROSS_PLATFORM STREQUAL "mps2")
  list(APPEND sources ${cross}/baremetal/startup.cpp ${cross}/baremetal/semihost.cpp)
else()
  list(APPEND sources ${cross}/platform_hosted.cpp)
endif()

# The flight flags of tests/codegen (generated code and what calls it),
# with the compiler's switch that keeps zeroing and copy loops as loops
# (else gcc calls memset at -O2 / -Os; docs/codegen.md "Flight flags").
set(flight_flags -fno-exceptions -fno-rtti -Wall -Wextra -Werror -pedantic -Wconversion
    -Wsign-conversion -Wshadow $<$<CXX_COMPILER_ID:GNU>:-fno-tree-loop-distribute-patterns>
    $<$<CXX_COMPILER_ID:Clang>:-fno-builtin>)
set(cross_nm ${CMAKE_NM})
if(NOT cross_nm)
  message(FATAL_ERROR "no nm for this toolchain (CMAKE_NM)")
endif()

string(REPLACE "," ";" opts "${JEZERO_CROSS_OPTS}")
foreach(opt IN LISTS opts)
  # The flight code alone, so that nm can check what it calls.
  add_library(flight_${opt} OBJECT ${flight_sources})
  target_include_directories(flight_${opt} PRIVATE ${golden} ${JEZERO_ROOT})
  target_compile_options(flight_${opt} PRIVATE -${opt} ${flight_flags})
  add_custom_target(flight_${opt}_nm ALL
    COMMAND sh ${cross}/nm_check.sh ${cross_nm} $<TARGET_OBJECTS:flight_${opt}>
    DEPENDS flight_${opt} COMMAND_EXPAND_LISTS VERBATIM)
  set(exe bitexact_${opt})
  add_executable(${exe} ${sources} $<TARGET_OBJECTS:flight_${opt}>)
  target_include_directories(${exe} PRIVATE ${golden} ${JEZERO_ROOT} ${JEZERO_CROSS_VECTORS_DIR})
  target_compile_options(${exe} PRIVATE -${opt} ${flight_flags})
  if(JEZERO_CROSS_PLATFORM STREQUAL "mps2")
    target_link_options(${exe} PRIVATE -T${cross}/baremetal/mps2.ld -Wl,-Map=${exe}.map)
    set_target_properties(${exe} PROPERTIES LINK_DEPENDS ${cross}/baremetal/mps2.ld SUFFIX .elf)
  endif()
  # The command line, one argument per line.
  set(cmd ${CMAKE_CROSSCOMPILING_EMULATOR} $<TARGET_FILE:${exe}>)
  list(JOIN cmd "\n" cmd_lines)
  file(GENERATE OUTPUT ${CMAKE_CURRENT_BINARY_DIR}/${exe}.run CONTENT "${cmd_lines}\n")
endforeach()
