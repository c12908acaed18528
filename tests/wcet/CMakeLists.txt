# target/ executive and target/host/ WCET analysis (docs/wcet.md).
# The executive is compiled with the flight flags against the golden
# tiny-random code of tests/codegen.
find_package(Threads REQUIRED)
set(wcet_flight_flags -fno-exceptions -fno-rtti -Wall -Wextra -Werror -pedantic -Wconversion
    -Wsign-conversion -Wshadow)
add_library(jezero_executive_tiny STATIC ${PROJECT_SOURCE_DIR}/target/executive.cpp)
target_link_libraries(jezero_executive_tiny PUBLIC jezero_generated_tiny)
target_include_directories(jezero_executive_tiny PUBLIC ${PROJECT_SOURCE_DIR})
target_compile_options(jezero_executive_tiny PRIVATE ${wcet_flight_flags})

jezero_test(test_wcet
  test_executive.cpp
  test_evt.cpp
  test_iid.cpp
  test_stack_usage.cpp
  test_parsers.cpp)
target_link_libraries(test_wcet PRIVATE jezero_wcet jezero_executive_tiny Threads::Threads)

# The whole command on the tiny fixture: few samples, the Cortex-M7 image only.
add_test(NAME wcet_cli_smoke
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/wcet_smoke.sh $<TARGET_FILE:jezero>
                 ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/wcet_smoke)
set_tests_properties(wcet_cli_smoke PROPERTIES LABELS "unit;cli" TIMEOUT 600)
