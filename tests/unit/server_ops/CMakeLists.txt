add_executable(tessera_server_ops_tests
  metrics_format_test.cpp
  ops_server_test.cpp
  render_request_test.cpp
)
target_include_directories(tessera_server_ops_tests PRIVATE
  ${CMAKE_SOURCE_DIR}/tests/unit/server ${CMAKE_SOURCE_DIR}/server/ops/src)
target_link_libraries(tessera_server_ops_tests PRIVATE tessera::server_ops tessera::server_core
  tessera::cli tessera::imageio tessera::import tessera::wire tessera::render_cpu tessera::dl
  GTest::gtest_main)
gtest_discover_tests(tessera_server_ops_tests)
