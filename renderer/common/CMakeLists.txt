# tessera::render_common — flattening, stroking, dashing, compositing math shared by backends.
add_library(tessera_render_common
  src/flatten.cpp
  src/dash.cpp
  src/stroke.cpp
  src/outline_writer.cpp
  src/color_convert.cpp
  src/proof_image.cpp
  src/color_manager.cpp
  src/colorant_routing.cpp
  src/icc_transform.cpp
  src/icc_cache.cpp
)
add_library(tessera::render_common ALIAS tessera_render_common)
target_include_directories(tessera_render_common PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(tessera_render_common PUBLIC tessera::dl tessera::render_api tessera::options)
# lcms2 2.14 (liblcms2-dev) for ICC color management; private: no lcms type is in a public header.
pkg_check_modules(LCMS2 REQUIRED IMPORTED_TARGET lcms2)
target_link_libraries(tessera_render_common PRIVATE PkgConfig::LCMS2)

# Display spaces for RGB output through OpenColorIO 2.1 (libopencolorio-dev); private: no OCIO
# type is in a public header. ocio/config.ocio is embedded as a raw string literal at build time
# (written verbatim, no @VAR@ substitution; the copy only touches the header when it changed).
pkg_check_modules(OCIO REQUIRED IMPORTED_TARGET OpenColorIO)
set(tessera_ocio_config_file ${CMAKE_CURRENT_SOURCE_DIR}/ocio/config.ocio)
file(READ ${tessera_ocio_config_file} tessera_ocio_config)
string(FIND "${tessera_ocio_config}" ")tessera_ocio\"" tessera_ocio_delimiter)
if(NOT tessera_ocio_delimiter EQUAL -1)
  message(FATAL_ERROR "ocio/config.ocio contains the raw-string delimiter )tessera_ocio\"")
endif()
file(READ ${CMAKE_CURRENT_SOURCE_DIR}/src/ocio_config.h.in tessera_ocio_config_prefix)
file(WRITE ${CMAKE_CURRENT_BINARY_DIR}/generated/ocio_config.h.tmp
  "${tessera_ocio_config_prefix}${tessera_ocio_config})tessera_ocio\";\n} // namespace tessera::render::detail\n")
configure_file(${CMAKE_CURRENT_BINARY_DIR}/generated/ocio_config.h.tmp
  ${CMAKE_CURRENT_BINARY_DIR}/generated/ocio_config.h COPYONLY)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${tessera_ocio_config_file}
  ${CMAKE_CURRENT_SOURCE_DIR}/src/ocio_config.h.in)
target_sources(tessera_render_common PRIVATE src/display_space.cpp)
target_include_directories(tessera_render_common PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/generated)
target_link_libraries(tessera_render_common PRIVATE PkgConfig::OCIO)

# Image samples for the backends (image_decode.h): raw 1..16-bit rows, PNG/JPEG/TIFF files
# through the codec module (tessera/codec/codec.h: OpenImageIO, loaded on first use), plus
# libjpeg for the CMYK JPEGs OpenImageIO turns into RGB; private: no libjpeg type is in a public
# header.
pkg_check_modules(JPEG REQUIRED IMPORTED_TARGET libjpeg)
target_sources(tessera_render_common PRIVATE src/image_decode.cpp src/cmyk_jpeg_source.cpp
  src/soft_mask_resampler.cpp src/image_file_source.cpp)
target_link_libraries(tessera_render_common PRIVATE PkgConfig::JPEG)
