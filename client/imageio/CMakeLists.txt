# tessera::imageio — image files in and out, through the codec module (tessera/codec/codec.h:
# OpenImageIO, loaded on first use), and libtiff directly for the separated (CMYK + spot) TIFF
# that OpenImageIO 2.4 cannot write at 16 bits (nchannel_tiff.cpp).
pkg_check_modules(TIFF REQUIRED IMPORTED_TARGET libtiff-4>=4.5)

add_library(tessera_imageio src/image_io.cpp src/alpha.cpp src/nchannel_io.cpp
  src/nchannel_tiff.cpp)
add_library(tessera::imageio ALIAS tessera_imageio)
target_include_directories(tessera_imageio PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(tessera_imageio PUBLIC tessera::render_api tessera::options
  PRIVATE tessera::dl PkgConfig::TIFF)
