add_executable(tessera_dl_tests
  builder_test.cpp
  validate_test.cpp
  validate_resources_test.cpp
  validate_lists_test.cpp
  validate_limits_test.cpp
  json_test.cpp
  json_errors_test.cpp
  validate_encoded_test.cpp
  sample_lists.cpp
  encoded_images.cpp
  codec_load_test.cpp
)
# The codec module and libjpeg: encoded_images.cpp writes the files the tests validate.
pkg_check_modules(JPEG REQUIRED IMPORTED_TARGET libjpeg)
target_link_libraries(tessera_dl_tests PRIVATE tessera::dl PkgConfig::JPEG
  GTest::gtest_main)
# data/: image files the tests read (malformed-iccp.png: a PNG whose ICC profile crashed
# OpenImageIO 2.4's decoder, found by tessera_svg_fuzz).
target_compile_definitions(tessera_dl_tests PRIVATE
  TESSERA_DL_TEST_DATA="${CMAKE_CURRENT_SOURCE_DIR}/data")
gtest_discover_tests(tessera_dl_tests)
