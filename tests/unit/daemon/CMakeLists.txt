add_executable(tessera_daemon_tests
  daemon_test_client.cpp
  daemon_handshake_test.cpp
  daemon_jobs_test.cpp
  daemon_process_test.cpp
)
target_link_libraries(tessera_daemon_tests PRIVATE tessera::server_daemon tessera::wire
  tessera::render_cpu tessera::dl GTest::gtest_main)
add_dependencies(tessera_daemon_tests tesserad)
target_compile_definitions(tessera_daemon_tests PRIVATE TESSERAD_PATH="$<TARGET_FILE:tesserad>")
gtest_discover_tests(tessera_daemon_tests)
