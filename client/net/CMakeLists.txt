# tessera::client — the client side of the session protocol (protocol/wire/PROTOCOL.md): sockets,
# hello, uploads, jobs with pipelining, cancel, ping, drain, and tile assembly. Links no renderer
# (tessera::render_api only for the image and tile types).
find_package(Threads REQUIRED)

add_library(tessera_client
  src/socket_stream.cpp
  src/connection.cpp
  src/connection_hello.cpp
  src/connection_reader.cpp
  src/tile_assembler.cpp
)
add_library(tessera::client ALIAS tessera_client)
target_include_directories(tessera_client PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(tessera_client PUBLIC tessera::wire tessera::dl tessera::render_api
  Threads::Threads PRIVATE tessera::options)
