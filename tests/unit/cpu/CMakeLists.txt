add_executable(tessera_cpu_tests coverage_test.cpp image_test.cpp nchannel_test.cpp shading_test.cpp
  tiling_test.cpp transparency_test.cpp pattern_test.cpp group_compositor_test.cpp)
target_link_libraries(tessera_cpu_tests PRIVATE tessera::render_cpu tessera::render_scene
  tessera::render_common tessera::dl GTest::gtest_main)
gtest_discover_tests(tessera_cpu_tests)
# image_test writes PNG and JPEG files with the dl tests' helper (the codec module, libjpeg).
pkg_check_modules(JPEG REQUIRED IMPORTED_TARGET libjpeg)
target_sources(tessera_cpu_tests PRIVATE ../dl/encoded_images.cpp)
target_include_directories(tessera_cpu_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/../dl
  ${PROJECT_SOURCE_DIR}/renderer/cpu/src)
target_link_libraries(tessera_cpu_tests PRIVATE PkgConfig::JPEG)
