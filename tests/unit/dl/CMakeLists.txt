add_executable(tessera_dl_tests
  builder_test.cpp
  validate_test.cpp
  validate_resources_test.cpp
  validate_lists_test.cpp
  validate_limits_test.cpp
  json_test.cpp
  json_errors_test.cpp
  sample_lists.cpp
)
target_link_libraries(tessera_dl_tests PRIVATE tessera::dl GTest::gtest_main)
gtest_discover_tests(tessera_dl_tests)
