# Unit tests for tessera::render_common: flattening, stroking, dashing, compositing math, color.
add_executable(tessera_common_tests
  flatten_test.cpp
  pixel_buffer_test.cpp
  stroke_test.cpp
  stroke_shapes_test.cpp
  dash_test.cpp
  composite_test.cpp
  composite_n_test.cpp
  stroke_bench_test.cpp
  color_manager_test.cpp
  blend_test.cpp
  display_space_test.cpp
)
# lcms2 directly: color_manager_test checks ColorConverter against transforms it builds itself.
pkg_check_modules(LCMS2 REQUIRED IMPORTED_TARGET lcms2)
target_link_libraries(tessera_common_tests PRIVATE tessera::render_common tessera::options
  PkgConfig::LCMS2 GTest::gtest_main)
target_compile_definitions(tessera_common_tests PRIVATE
  TESSERA_SCENES_DIR="${TESSERA_SCENES_DIR}")
gtest_discover_tests(tessera_common_tests)
# image_decode_test writes PNG/JPEG/TIFF files with the dl tests' helper (the codec module,
# libjpeg).
pkg_check_modules(JPEG REQUIRED IMPORTED_TARGET libjpeg)
target_sources(tessera_common_tests PRIVATE image_decode_test.cpp ../dl/encoded_images.cpp)
# ../dl: the encoded-image helper; renderer/common/src: combinedGridSize (soft_mask_resampler.h).
target_include_directories(tessera_common_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/../dl
  ${PROJECT_SOURCE_DIR}/renderer/common/src)
target_link_libraries(tessera_common_tests PRIVATE PkgConfig::JPEG)
