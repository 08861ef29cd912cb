# tessera::import — documents (PDF, SVG, XPS, ... through MuPDF) to display lists.
#
# MuPDF 1.21 links statically (ENVIRONMENT.md). Debian builds it without ICC support (its
# color-lcms.o is empty), so FZ_ENABLE_ICC=0 keeps our view of its headers equal to its build.
# Embedded ICC profiles reach the display list anyway: see src/icc_space_installer.h.
find_path(TESSERA_MUPDF_INCLUDE_DIR mupdf/fitz.h REQUIRED)
set(tessera_mupdf_libs mupdf mupdf-third mujs gumbo openjp2 jbig2dec jpeg harfbuzz freetype z m)

add_library(tessera_import
  src/importer.cpp
  src/document_sniffer.cpp
  src/mupdf_calls.cpp
  src/import_device.cpp
  src/page_translator.cpp
  src/page_translator_text.cpp
  src/page_translator_paint.cpp
  src/path_converter.cpp
  src/color_mapper.cpp
  src/icc_space_installer.cpp
  src/tint_sampler.cpp
  src/image_converter.cpp
  src/jpx_decoder.cpp
  src/shading_converter.cpp
  src/patch_mesh_decoder.cpp
  src/svg_repair.cpp
  src/svg/svg_import.cpp
  src/svg/svg_parse.cpp
  src/svg/svg_css.cpp
  src/svg/svg_values.cpp
  src/svg/svg_style.cpp
  src/svg/svg_geometry.cpp
  src/svg/svg_converter.cpp
  src/svg/svg_paint.cpp
  src/svg/svg_masking.cpp
  src/svg/svg_image.cpp
  src/svg/svg_raster.cpp
  src/svg/svg_font.cpp
  src/svg/svg_text.cpp
)
add_library(tessera::import ALIAS tessera_import)
target_include_directories(tessera_import PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_include_directories(tessera_import SYSTEM PRIVATE ${TESSERA_MUPDF_INCLUDE_DIR})
target_compile_definitions(tessera_import PRIVATE FZ_ENABLE_ICC=0)
# The SVG front end: libxml2 for XML, SVG++ (header-only, Boost) for value grammars.
pkg_check_modules(LIBXML2 REQUIRED IMPORTED_TARGET libxml-2.0)
# SVG text: fontconfig finds faces, HarfBuzz shapes runs and gives glyph outlines.
pkg_check_modules(FONTCONFIG REQUIRED IMPORTED_TARGET fontconfig)
pkg_check_modules(HARFBUZZ REQUIRED IMPORTED_TARGET harfbuzz)
# JPX color where MuPDF's decode cannot give it (src/jpx_decoder.h; MuPDF links it anyway),
# and the importer tests' JPX encoder.
pkg_check_modules(OPENJP2 REQUIRED IMPORTED_TARGET GLOBAL libopenjp2)
find_path(TESSERA_SVGPP_INCLUDE_DIR svgpp/svgpp.hpp REQUIRED)
find_package(Boost 1.74 REQUIRED)
target_include_directories(tessera_import SYSTEM PRIVATE ${TESSERA_SVGPP_INCLUDE_DIR})
target_link_libraries(tessera_import PUBLIC tessera::dl tessera::options
  PRIVATE ${tessera_mupdf_libs} PkgConfig::LIBXML2 PkgConfig::FONTCONFIG PkgConfig::HARFBUZZ
  PkgConfig::OPENJP2 Boost::headers)
