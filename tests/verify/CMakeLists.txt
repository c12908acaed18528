# verifier tests: the parts on hand-made inputs (GoogleTest), then the CLI end
# to end on the tiny fixture with short episodes: one rank, two ranks under
# mpirun (same report.json, byte for byte), a failing criterion, the pipeline.
jezero_test(test_verify test_verify.cpp test_ensemble_flight_code.cpp)
target_link_libraries(test_verify PRIVATE jezero_verify jezero_generated_tiny)

set(verify_work ${CMAKE_CURRENT_BINARY_DIR}/work)
add_test(NAME verify_closed_loop_tiny
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/closed_loop_tiny.sh $<TARGET_FILE:jezero>
                 ${PROJECT_SOURCE_DIR} ${verify_work})
set_tests_properties(verify_closed_loop_tiny PROPERTIES LABELS "unit;cli;verify"
                     FIXTURES_SETUP verify_tiny)

# mpirun refuses root unless told (CI containers run as root).
add_test(NAME verify_mpi_two_ranks_equal_one
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/mpi_two_ranks.sh $<TARGET_FILE:jezero>
                 ${PROJECT_SOURCE_DIR} ${verify_work})
set_tests_properties(verify_mpi_two_ranks_equal_one PROPERTIES LABELS "unit;cli;verify"
                     FIXTURES_REQUIRED verify_tiny
                     ENVIRONMENT "OMPI_ALLOW_RUN_AS_ROOT=1;OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1")

add_test(NAME verify_failing_criterion
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/failing_criterion.sh $<TARGET_FILE:jezero>
                 ${PROJECT_SOURCE_DIR} ${verify_work})
set_tests_properties(verify_failing_criterion PROPERTIES LABELS "unit;cli;verify"
                     FIXTURES_REQUIRED verify_tiny)

add_test(NAME pipeline_tiny
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/pipeline_tiny.sh $<TARGET_FILE:jezero>
                 ${PROJECT_SOURCE_DIR} ${verify_work})
set_tests_properties(pipeline_tiny PROPERTIES LABELS "unit;cli;verify"
                     FIXTURES_REQUIRED verify_tiny)

# The calibration and WCET-input flights (tiny fixture, 6 s episodes).
jezero_test(test_flight_frames test_flight_frames.cpp)
target_link_libraries(test_flight_frames PRIVATE jezero_verify)

# The same on a tiny ensemble (agent 1 the mean of two networks).
add_test(NAME pipeline_tiny_ensemble
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/pipeline_tiny_ensemble.sh $<TARGET_FILE:jezero>
                 ${PROJECT_SOURCE_DIR} ${verify_work})
set_tests_properties(pipeline_tiny_ensemble PROPERTIES LABELS "unit;cli;verify"
                     FIXTURES_REQUIRED verify_tiny)
