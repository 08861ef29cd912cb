# tessera::render_common — flattening, stroking, dashing, compositing math shared by backends.
add_library(tessera_render_common
  src/flatten.cpp
  src/dash.cpp
  src/stroke.cpp
  src/outline_writer.cpp
  src/color_convert.cpp
)
add_library(tessera::render_common ALIAS tessera_render_common)
target_include_directories(tessera_render_common PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(tessera_render_common PUBLIC tessera::dl tessera::options)
