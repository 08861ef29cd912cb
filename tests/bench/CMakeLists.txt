# tessera::bench — whole-scene benchmarks (Tessera and the Cairo peer); `tessera-bench` — its main.
find_package(CLI11 CONFIG REQUIRED)
pkg_check_modules(CAIRO REQUIRED IMPORTED_TARGET cairo)

add_library(tessera_bench
  src/bench_command_line.cpp
  src/cairo_replay.cpp
  src/scene_bench.cpp
  src/timing_stats.cpp
  src/librsvg_parse.cpp
)
add_library(tessera::bench ALIAS tessera_bench)
target_include_directories(tessera_bench PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(tessera_bench
  PUBLIC tessera::dl tessera::render_api tessera::options
  PRIVATE tessera::cli tessera::render_backends PkgConfig::CAIRO CLI11::CLI11)

# librsvg's parse for --import-only --engine librsvg (optional: librsvg2-dev).
pkg_check_modules(BENCH_RSVG IMPORTED_TARGET librsvg-2.0)
if(BENCH_RSVG_FOUND)
  target_compile_definitions(tessera_bench PRIVATE TESSERA_BENCH_WITH_LIBRSVG=1)
  target_link_libraries(tessera_bench PRIVATE PkgConfig::BENCH_RSVG)
endif()

add_executable(tessera_bench_exe src/main.cpp)
set_target_properties(tessera_bench_exe PROPERTIES OUTPUT_NAME tessera-bench)
target_link_libraries(tessera_bench_exe PRIVATE tessera::bench tessera::options)

add_executable(tessera_bench_tests bench_test.cpp)
target_link_libraries(tessera_bench_tests PRIVATE tessera::bench tessera::options GTest::gtest_main)
gtest_discover_tests(tessera_bench_tests)
add_subdirectory(device)
