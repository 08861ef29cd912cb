add_executable(tessera_cpu_tests coverage_test.cpp tiling_test.cpp)
target_link_libraries(tessera_cpu_tests PRIVATE tessera::render_cpu tessera::dl GTest::gtest_main)
gtest_discover_tests(tessera_cpu_tests)
