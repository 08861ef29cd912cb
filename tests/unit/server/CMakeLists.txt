add_executable(tessera_server_tests
  buffer_pool_test.cpp
  job_plan_test.cpp
  job_queue_test.cpp
  scheduler_test.cpp
  scheduler_fallback_test.cpp
  scheduler_stress_test.cpp
  prepared_cache_test.cpp
)
target_link_libraries(tessera_server_tests PRIVATE tessera::server_core tessera::render_cpu
  tessera::render_gpu tessera::dl
  GTest::gtest_main)
gtest_discover_tests(tessera_server_tests)
