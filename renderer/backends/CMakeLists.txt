# tessera::render_backends — createRenderer(kind): the one place that knows every backend.
add_library(tessera_render_backends backends.cpp)
add_library(tessera::render_backends ALIAS tessera_render_backends)
target_include_directories(tessera_render_backends PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(tessera_render_backends PUBLIC tessera::render_api tessera::render_gpu
  PRIVATE tessera::render_cpu)
