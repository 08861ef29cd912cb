# tessera::render_common — flattening, stroking, dashing, compositing math shared by backends.
add_library(tessera_render_common
  src/flatten.cpp
  src/dash.cpp
  src/stroke.cpp
  src/outline_writer.cpp
  src/color_convert.cpp
  src/color_manager.cpp
  src/colorant_routing.cpp
  src/icc_transform.cpp
  src/icc_cache.cpp
)
add_library(tessera::render_common ALIAS tessera_render_common)
target_include_directories(tessera_render_common PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(tessera_render_common PUBLIC tessera::dl tessera::options)
# lcms2 2.14 (liblcms2-dev) for ICC color management; private: no lcms type is in a public header.
pkg_check_modules(LCMS2 REQUIRED IMPORTED_TARGET lcms2)
target_link_libraries(tessera_render_common PRIVATE PkgConfig::LCMS2)
