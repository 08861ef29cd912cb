# tessera::imageio — image files in and out, through OpenImageIO only.
pkg_check_modules(OIIO REQUIRED IMPORTED_TARGET OpenImageIO)

add_library(tessera_imageio src/image_io.cpp src/alpha.cpp)
add_library(tessera::imageio ALIAS tessera_imageio)
target_include_directories(tessera_imageio PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(tessera_imageio PUBLIC tessera::render_api tessera::options
  PRIVATE PkgConfig::OIIO)
