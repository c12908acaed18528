jezero_test(test_common test_sha256.cpp test_atomic_file.cpp test_stats.cpp)
target_link_libraries(test_common PRIVATE jezero_common)
