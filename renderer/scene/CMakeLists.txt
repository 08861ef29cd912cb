# tessera::render_scene — what both backends draw from: a display list prepared for one transform
# and output (device-space geometry, resolved colors, shading and image paints) and its per-render
# binning into tiles. The CPU backend rasterizes it; the GPU backend uploads it.
add_library(tessera_render_scene
  src/image_paint.cpp
  src/mesh_paint.cpp
  src/pattern_period.cpp
  src/prepared_scene.cpp
  src/shading_paint.cpp
  src/thread_pool.cpp
)
add_library(tessera::render_scene ALIAS tessera_render_scene)
target_include_directories(tessera_render_scene PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(tessera_render_scene PUBLIC tessera::render_api tessera::render_common)
