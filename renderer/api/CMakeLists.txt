# tessera::render_api — the Renderer interface, targets, options, the null backend.
add_library(tessera_render_api src/renderer.cpp src/null_renderer.cpp)
add_library(tessera::render_api ALIAS tessera_render_api)
target_include_directories(tessera_render_api PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(tessera_render_api PUBLIC tessera::dl)
