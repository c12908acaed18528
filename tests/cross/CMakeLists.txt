# The generated flight code bit-exact on the flight targets
# (docs/cross-targets.md): the host writes the test vectors with the integer
# reference interpreter, tests/cross/project builds the golden tiny-random
# code with them once per toolchain in cmake/toolchains/ (an ExternalProject
# each, gcc at -O0, -O2, -Os; clang at -O2 on the host; gcc for x86-64-v2,
# a vector target, at -O2 and -O3), and the CTests
# (label `cross`) run each program natively, under qemu-user or on QEMU's
# MPS2 images with semihosting.
option(JEZERO_CROSS "Build and run the cross-target bit-exactness tests" ON)
if(NOT JEZERO_CROSS)
  return()
endif()
set(JEZERO_CROSS_JOBS 1 CACHE STRING "Parallel jobs inside each cross build")

add_executable(cross_make_vectors make_vectors.cpp)
target_link_libraries(cross_make_vectors PRIVATE jezero_codegen jezero_common spdlog::spdlog)
target_compile_definitions(cross_make_vectors PRIVATE JEZERO_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
jezero_warnings(cross_make_vectors)

set(vectors_dir ${CMAKE_CURRENT_BINARY_DIR}/vectors)
file(GLOB tiny_bundle CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/models/fixtures/tiny-random/*)
add_custom_command(OUTPUT ${vectors_dir}/cross_vectors.hpp
                   COMMAND ${CMAKE_COMMAND} -E make_directory ${vectors_dir}
                   COMMAND cross_make_vectors ${vectors_dir}/cross_vectors.hpp
                   DEPENDS cross_make_vectors ${tiny_bundle}
                   COMMENT "Cross-target test vectors (integer reference interpreter)")
add_custom_target(cross_vectors DEPENDS ${vectors_dir}/cross_vectors.hpp)
# The same with one expected value off by one LSB: the harness must say so.
set(perturbed_dir ${CMAKE_CURRENT_BINARY_DIR}/vectors-perturbed)
add_custom_command(OUTPUT ${perturbed_dir}/cross_vectors.hpp
                   COMMAND ${CMAKE_COMMAND} -E make_directory ${perturbed_dir}
                   COMMAND cross_make_vectors ${perturbed_dir}/cross_vectors.hpp --perturb
                   DEPENDS cross_make_vectors ${tiny_bundle}
                   COMMENT "Cross-target test vectors, one value perturbed")
add_custom_target(cross_vectors_perturbed DEPENDS ${perturbed_dir}/cross_vectors.hpp)

include(ExternalProject)
# toolchain file, test name stem, compilers and emulator it needs, optimisation levels
set(cross_targets
    "aarch64-linux-gnu|aarch64_linux_gcc|aarch64-linux-gnu-g++,qemu-aarch64|O0,O2,Os"
    "arm-linux-gnueabihf|armhf_linux_gcc|arm-linux-gnueabihf-g++,qemu-arm|O0,O2,Os"
    "cortex-m4|cortex_m4_an386_gcc|arm-none-eabi-g++,qemu-system-arm|O0,O2,Os"
    "cortex-m7|cortex_m7_an500_gcc|arm-none-eabi-g++,qemu-system-arm|O0,O2,Os"
    "host-clang|host_clang|clang++|O2"
    "host-x86-64-v2|host_x86_64_v2_gcc|g++|O2,O3")
foreach(entry IN LISTS cross_targets)
  string(REPLACE "|" ";" fields "${entry}")
  list(GET fields 0 toolchain)
  list(GET fields 1 stem)
  list(GET fields 2 programs)
  list(GET fields 3 opts)
  string(REPLACE "," ";" programs "${programs}")
  string(REPLACE "," ";" opt_list "${opts}")
  set(missing "")
  foreach(p IN LISTS programs)
    find_program(cross_found_${p} ${p})
    if(NOT cross_found_${p})
      list(APPEND missing ${p})
    endif()
  endforeach()
  if(missing)
    # Not silently skipped: a failing test says what to install.
    message(WARNING "cross target ${toolchain}: ${missing} not found (run scripts/bootstrap)")
    add_test(NAME cross_${stem}_toolchain
             COMMAND ${CMAKE_COMMAND} -E echo "missing ${missing}: run scripts/bootstrap")
    set_tests_properties(cross_${stem}_toolchain PROPERTIES LABELS cross WILL_FAIL TRUE)
    continue()
  endif()
  set(bin ${CMAKE_CURRENT_BINARY_DIR}/${toolchain})
  ExternalProject_Add(cross_${toolchain}
    SOURCE_DIR ${CMAKE_CURRENT_SOURCE_DIR}/project
    BINARY_DIR ${bin}
    CMAKE_ARGS -DCMAKE_TOOLCHAIN_FILE=${PROJECT_SOURCE_DIR}/cmake/toolchains/${toolchain}.cmake
               -DJEZERO_ROOT=${PROJECT_SOURCE_DIR} -DJEZERO_CROSS_VECTORS_DIR=${vectors_dir}
               -DJEZERO_CROSS_OPTS=${opts}
    BUILD_COMMAND ${CMAKE_COMMAND} --build ${bin} -j ${JEZERO_CROSS_JOBS}
    INSTALL_COMMAND ""
    BUILD_ALWAYS ON
    DEPENDS cross_vectors)
  foreach(opt IN LISTS opt_list)
    add_test(NAME cross_${stem}_${opt}
             COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/check.sh ${bin}/bitexact_${opt}.run 240)
    set_tests_properties(cross_${stem}_${opt} PROPERTIES LABELS cross TIMEOUT 300)
  endforeach()
endforeach()

# The harness itself: on the host build with the perturbed vectors the
# program must fail and name the first mismatch (pair 0, agent band 1).
if(TARGET cross_host-clang)
  set(bin ${CMAKE_CURRENT_BINARY_DIR}/host-clang-perturbed)
  ExternalProject_Add(cross_host-clang-perturbed
    SOURCE_DIR ${CMAKE_CURRENT_SOURCE_DIR}/project
    BINARY_DIR ${bin}
    CMAKE_ARGS -DCMAKE_TOOLCHAIN_FILE=${PROJECT_SOURCE_DIR}/cmake/toolchains/host-clang.cmake
               -DJEZERO_ROOT=${PROJECT_SOURCE_DIR} -DJEZERO_CROSS_VECTORS_DIR=${perturbed_dir}
               -DJEZERO_CROSS_OPTS=O2
    BUILD_COMMAND ${CMAKE_COMMAND} --build ${bin} -j ${JEZERO_CROSS_JOBS}
    INSTALL_COMMAND ""
    BUILD_ALWAYS ON
    DEPENDS cross_vectors_perturbed)
  add_test(NAME cross_harness_detects_mismatch COMMAND ${bin}/bitexact_O2)
  set_tests_properties(cross_harness_detects_mismatch PROPERTIES LABELS cross
    PASS_REGULAR_EXPRESSION "gnc_step mismatch: agent band 1 pair 0.*FAIL gnc_step: 600 checked, 1 mismatched.*FAIL\n$")
endif()
