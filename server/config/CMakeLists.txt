# tessera::server_config — tesserad's settings: the embedded default TOML, config files, flags.
find_package(tomlplusplus CONFIG REQUIRED)
find_package(CLI11 CONFIG REQUIRED)

# default.toml is embedded as a raw string literal at build time.
set(tessera_default_config_header ${CMAKE_CURRENT_BINARY_DIR}/generated/default_config.h)
file(READ ${CMAKE_CURRENT_SOURCE_DIR}/default.toml tessera_default_config)
configure_file(${CMAKE_CURRENT_SOURCE_DIR}/src/default_config.h.in ${tessera_default_config_header} @ONLY)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/default.toml)

add_library(tessera_server_config src/daemon_config.cpp src/listen_address.cpp)
add_library(tessera::server_config ALIAS tessera_server_config)
target_include_directories(tessera_server_config PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include
  PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/generated)
target_compile_definitions(tessera_server_config PRIVATE TESSERA_VERSION="${PROJECT_VERSION}")
target_link_libraries(tessera_server_config PUBLIC tessera::dl tessera::render_api tessera::options
  PRIVATE tomlplusplus::tomlplusplus CLI11::CLI11)
