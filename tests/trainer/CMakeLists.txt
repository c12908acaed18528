jezero_test(test_trainer test_replay.cpp test_sac.cpp test_checkpoint.cpp test_export.cpp
            test_dagger.cpp test_estimator_split.cpp test_estimator_probe.cpp
            test_bundle_scenario.cpp test_frame_chain.cpp test_random_pairs.cpp
            test_own_flight_figures.cpp test_navigation_filter.cpp test_ensemble.cpp)
target_link_libraries(test_trainer PRIVATE jezero_trainer)
jezero_test(test_attack test_attack.cpp test_detector.cpp)
target_link_libraries(test_attack PRIVATE jezero_trainer)
