# Unit tests per room (tests/<room>/), one GoogleTest binary per room.
# JEZERO_SOURCE_DIR lets tests load the shipped scenario and data.
function(jezero_test name)
  add_executable(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE GTest::gtest_main GTest::gmock)
  target_compile_definitions(${name} PRIVATE JEZERO_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  jezero_warnings(${name})
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES LABELS unit)
endfunction()

add_subdirectory(common)
add_subdirectory(sim)
add_subdirectory(nn)
add_subdirectory(codegen)
add_subdirectory(trainer)
add_subdirectory(cross)
add_subdirectory(wcet)
add_subdirectory(verify)

add_test(NAME readme_matches_ci
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/repo/readme_matches_ci.sh ${PROJECT_SOURCE_DIR})
set_tests_properties(readme_matches_ci PROPERTIES LABELS unit)

add_test(NAME fly_smoke
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/app/fly_smoke.sh $<TARGET_FILE:jezero> ${PROJECT_SOURCE_DIR})
set_tests_properties(fly_smoke PROPERTIES LABELS "unit;cli")

add_test(NAME explain_state_smoke
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/app/explain_state_smoke.sh $<TARGET_FILE:jezero> ${PROJECT_SOURCE_DIR})
set_tests_properties(explain_state_smoke PROPERTIES LABELS "unit;cli")

add_test(NAME train_smoke
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/app/train_smoke.sh $<TARGET_FILE:jezero> ${PROJECT_SOURCE_DIR})
set_tests_properties(train_smoke PROPERTIES LABELS "unit;cli")

add_test(NAME ensemble_smoke
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/app/ensemble_smoke.sh $<TARGET_FILE:jezero> ${PROJECT_SOURCE_DIR})
set_tests_properties(ensemble_smoke PROPERTIES LABELS "unit;cli")

add_test(NAME attack_tables_smoke
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/app/attack_tables_smoke.sh $<TARGET_FILE:jezero> ${PROJECT_SOURCE_DIR})
set_tests_properties(attack_tables_smoke PROPERTIES LABELS "unit;cli")
