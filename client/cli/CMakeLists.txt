# tessera::cli — the `tessera` command implementations (testable); `tessera` — its thin main.
find_package(CLI11 CONFIG REQUIRED)

add_library(tessera_cli
  src/command_line.cpp
  src/document_loader.cpp
  src/nchannel_output.cpp
  src/render_command.cpp
  src/render_request.cpp
  src/remote_render.cpp
)
add_library(tessera::cli ALIAS tessera_cli)
target_include_directories(tessera_cli PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_compile_definitions(tessera_cli PRIVATE TESSERA_VERSION="${PROJECT_VERSION}")
target_link_libraries(tessera_cli
  PUBLIC tessera::dl tessera::render_api tessera::options
  PRIVATE tessera::import tessera::imageio tessera::render_backends tessera::render_common
    tessera::client CLI11::CLI11)

add_executable(tessera_exe src/main.cpp)
set_target_properties(tessera_exe PROPERTIES OUTPUT_NAME tessera)
target_link_libraries(tessera_exe PRIVATE tessera::cli tessera::options)
