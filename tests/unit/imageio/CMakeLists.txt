pkg_check_modules(OIIO REQUIRED IMPORTED_TARGET OpenImageIO)
add_executable(tessera_imageio_tests image_io_test.cpp)
# OIIO directly too: the tests write and inspect files behind the library's back.
target_link_libraries(tessera_imageio_tests PRIVATE tessera::imageio tessera::options
  PkgConfig::OIIO GTest::gtest_main)
gtest_discover_tests(tessera_imageio_tests)
