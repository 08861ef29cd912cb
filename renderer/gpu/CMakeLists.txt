# tessera::render_gpu — the GPU backend (paper §4–7): EGL + OpenGL 4.5 core, stencil-then-cover,
# framebuffer-instance pools, NChannel layers. EGL appears only in src/egl_context.cpp.
add_library(tessera_render_gpu
  src/egl_context.cpp
  src/framebuffer_pool.cpp
  src/gl_api.cpp
  src/gpu_clips.cpp
  src/gpu_readback.cpp
  src/gpu_renderer.cpp
  src/gpu_transparency.cpp
  src/gpu_scene.cpp
  src/programs.cpp
)
add_library(tessera::render_gpu ALIAS tessera_render_gpu)
target_include_directories(tessera_render_gpu PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
pkg_check_modules(EGL REQUIRED IMPORTED_TARGET egl)
find_package(spdlog REQUIRED)
target_link_libraries(tessera_render_gpu PUBLIC tessera::render_api
  PRIVATE tessera::render_scene tessera::render_common tessera::render_cpu PkgConfig::EGL
  spdlog::spdlog)

# Every GLSL file under shaders/ is embedded as a raw string literal (shader_sources.h, one
# constant per file: path.vert → kShader_path_vert); the header is rewritten only when a shader
# changed, and editing a shader re-runs this.
file(GLOB tessera_gpu_shaders CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/shaders/*.vert
  ${CMAKE_CURRENT_SOURCE_DIR}/shaders/*.frag ${CMAKE_CURRENT_SOURCE_DIR}/shaders/*.glsl)
list(SORT tessera_gpu_shaders)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${tessera_gpu_shaders})
set(tessera_gpu_shader_header "#pragma once\n// Generated from renderer/gpu/shaders by CMake; do not edit.\nnamespace tessera::gpu::shaders {\n")
foreach(shader ${tessera_gpu_shaders})
  get_filename_component(name ${shader} NAME)
  string(REPLACE "." "_" symbol ${name})
  file(READ ${shader} source)
  string(FIND "${source}" ")glsl\"" delimiter)
  if(NOT delimiter EQUAL -1)
    message(FATAL_ERROR "${shader} contains the raw-string delimiter )glsl\"")
  endif()
  string(APPEND tessera_gpu_shader_header "inline constexpr const char* k_${symbol} = R\"glsl(${source})glsl\";\n")
endforeach()
string(APPEND tessera_gpu_shader_header "} // namespace tessera::gpu::shaders\n")
file(WRITE ${CMAKE_CURRENT_BINARY_DIR}/generated/shader_sources.h.tmp "${tessera_gpu_shader_header}")
configure_file(${CMAKE_CURRENT_BINARY_DIR}/generated/shader_sources.h.tmp
  ${CMAKE_CURRENT_BINARY_DIR}/generated/shader_sources.h COPYONLY)
target_include_directories(tessera_render_gpu PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/generated)
