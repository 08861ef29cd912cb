add_executable(tessera_wire_tests
  frame_test.cpp
  sha256_test.cpp
  resource_store_test.cpp
  messages_test.cpp
  tile_test.cpp
  job_params_test.cpp
  display_list_codec_test.cpp
  submit_job_test.cpp
  decode_limits_test.cpp
  render_roundtrip_test.cpp
  garbage_test.cpp
  list_cache_test.cpp
  wire_test_util.cpp
  ../dl/sample_lists.cpp
)
target_include_directories(tessera_wire_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/../dl)
target_link_libraries(tessera_wire_tests PRIVATE tessera::wire tessera::wire_schema
  tessera::render_cpu tessera::dl GTest::gtest_main)
gtest_discover_tests(tessera_wire_tests)
