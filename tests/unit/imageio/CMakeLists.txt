pkg_check_modules(OIIO REQUIRED IMPORTED_TARGET OpenImageIO)
pkg_check_modules(TIFF REQUIRED IMPORTED_TARGET libtiff-4)
add_executable(tessera_imageio_tests image_io_test.cpp nchannel_io_test.cpp)
# OIIO and libtiff directly too: the tests write and inspect files behind the library's back.
target_link_libraries(tessera_imageio_tests PRIVATE tessera::imageio tessera::options
  PkgConfig::OIIO PkgConfig::TIFF GTest::gtest_main)
gtest_discover_tests(tessera_imageio_tests)
