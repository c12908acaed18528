# codegen tests. The golden output for the tiny fixture bundle is compiled
# with the flight flags into its own library and checked bit for bit
# against the integer reference interpreter.
set(JEZERO_GOLDEN_TINY ${CMAKE_CURRENT_SOURCE_DIR}/golden/tiny-random)
set(JEZERO_GENERATED_SOURCES jezero_agent1.cpp jezero_agent2.cpp jezero_agent3.cpp
    jezero_detector.cpp jezero_flight.cpp jezero_tables.cpp)
list(TRANSFORM JEZERO_GENERATED_SOURCES PREPEND ${JEZERO_GOLDEN_TINY}/ OUTPUT_VARIABLE golden_tiny_sources)

# Flight flags (generated/ and target/ rules): no exceptions, no RTTI, all
# warnings fatal, and loops stay loops (gcc and clang otherwise call memset /
# memcpy for zeroing and copy loops at -O2 / -Os; docs/codegen.md).
set(JEZERO_FLIGHT_FLAGS -fno-exceptions -fno-rtti -Wall -Wextra -Werror -pedantic -Wconversion
    -Wsign-conversion -Wshadow $<$<CXX_COMPILER_ID:GNU>:-fno-tree-loop-distribute-patterns>
    $<$<CXX_COMPILER_ID:Clang>:-fno-builtin>)
add_library(jezero_generated_tiny STATIC ${golden_tiny_sources})
target_include_directories(jezero_generated_tiny PUBLIC ${JEZERO_GOLDEN_TINY})
target_link_libraries(jezero_generated_tiny PUBLIC jezero_target)
target_compile_options(jezero_generated_tiny PRIVATE ${JEZERO_FLIGHT_FLAGS})

jezero_test(test_codegen
  test_primitives.cpp
  test_float_model.cpp
  test_bitexact.cpp
  test_golden.cpp
  test_errors.cpp)
target_link_libraries(test_codegen PRIVATE jezero_codegen jezero_generated_tiny)

# gcc and clang over the golden files with the flight flags, nm free of
# allocation, UBSan on random and extreme inputs.
add_test(NAME codegen_flight_matrix
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/flight_matrix.sh ${PROJECT_SOURCE_DIR}
                 ${JEZERO_GOLDEN_TINY} ${CMAKE_CURRENT_BINARY_DIR}/flight_matrix)
set_tests_properties(codegen_flight_matrix PROPERTIES LABELS unit)

# The CLI regenerates the golden output byte for byte.
add_test(NAME codegen_golden_cli
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/golden_cli.sh $<TARGET_FILE:jezero>
                 ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/golden_cli)
set_tests_properties(codegen_golden_cli PROPERTIES LABELS "unit;cli")

# generated/ is the shipped bundle's flight code: CI regenerates it and fails
# on any byte difference (skipped until models/jezero-v1 is committed).
add_test(NAME codegen_generated_current
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/generated_check.sh $<TARGET_FILE:jezero>
                 ${PROJECT_SOURCE_DIR} models/jezero-v1 generated)
set_tests_properties(codegen_generated_current PROPERTIES LABELS "unit;cli" SKIP_RETURN_CODE 77)
# The same check on a copy of the tiny fixture: passes, and fails on a
# changed byte, an extra or missing file, a changed bundle.
add_test(NAME codegen_generated_check_selftest
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/generated_check_selftest.sh $<TARGET_FILE:jezero>
                 ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/generated_check_selftest)
set_tests_properties(codegen_generated_check_selftest PROPERTIES LABELS "unit;cli")
