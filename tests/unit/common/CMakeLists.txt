# Unit tests for tessera::render_common: flattening, stroking, dashing, compositing math.
add_executable(tessera_common_tests
  flatten_test.cpp
  stroke_test.cpp
  stroke_shapes_test.cpp
  dash_test.cpp
  composite_test.cpp
  stroke_bench_test.cpp
)
target_link_libraries(tessera_common_tests PRIVATE tessera::render_common tessera::options
  GTest::gtest_main)
target_compile_definitions(tessera_common_tests PRIVATE
  TESSERA_SCENES_DIR="${TESSERA_SCENES_DIR}")
gtest_discover_tests(tessera_common_tests)
