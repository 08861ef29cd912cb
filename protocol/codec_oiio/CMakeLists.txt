# libtessera_codec_oiio.so: the image codecs of tessera/codec/codec.h on OpenImageIO, a module
# that tessera::codec::codecs() loads on first use (see codec.h for why). It links OpenImageIO
# and nothing of Tessera; only its entry point is exported.
pkg_check_modules(OIIO REQUIRED IMPORTED_TARGET OpenImageIO)
add_library(tessera_codec_oiio MODULE oiio_codecs.cpp)
target_include_directories(tessera_codec_oiio PRIVATE ${PROJECT_SOURCE_DIR}/protocol/include)
target_link_libraries(tessera_codec_oiio PRIVATE tessera::options PkgConfig::OIIO)
set_target_properties(tessera_codec_oiio PROPERTIES
  CXX_VISIBILITY_PRESET hidden
  VISIBILITY_INLINES_HIDDEN ON
  LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib/tessera)
install(TARGETS tessera_codec_oiio LIBRARY DESTINATION lib/tessera)
