add_executable(tessera_cpu_tests coverage_test.cpp image_test.cpp nchannel_test.cpp shading_test.cpp
  tiling_test.cpp)
target_link_libraries(tessera_cpu_tests PRIVATE tessera::render_cpu tessera::render_common tessera::dl
  GTest::gtest_main)
gtest_discover_tests(tessera_cpu_tests)
