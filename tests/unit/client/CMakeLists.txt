# Unit tests of tessera::client and tessera::load, against a scripted fake server on a Unix
# socket (the real daemon has its own tests).
find_package(nlohmann_json REQUIRED)
add_executable(tessera_client_tests
  connection_test.cpp
  load_report_test.cpp
  fake_server.cpp
  ../dl/sample_lists.cpp
)
target_include_directories(tessera_client_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/../dl)
target_link_libraries(tessera_client_tests PRIVATE tessera::client tessera::load tessera::wire
  tessera::dl nlohmann_json::nlohmann_json tessera::options GTest::gtest_main)
gtest_discover_tests(tessera_client_tests)
