# tessera::wire_types — the in-memory job parameters (header only), shared by the wire codec and
# the server core.
add_library(tessera_wire_types INTERFACE)
add_library(tessera::wire_types ALIAS tessera_wire_types)
target_include_directories(tessera_wire_types INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(tessera_wire_types INTERFACE tessera::dl tessera::render_api)

# tessera::wire — the socket protocol: framing, the FlatBuffers schema and the payload codecs.
# Debian's package is spelled FlatBuffers (FlatBuffersConfig.cmake); `flatbuffers` is not found.
find_package(FlatBuffers CONFIG REQUIRED)

# The C++ for the schema is generated at build time into the build tree, private to the library.
set(tessera_wire_schemas
  ${CMAKE_CURRENT_SOURCE_DIR}/schema/display_list.fbs
  ${CMAKE_CURRENT_SOURCE_DIR}/schema/messages.fbs)
set(tessera_wire_generated_dir ${CMAKE_CURRENT_BINARY_DIR}/generated)
set(tessera_wire_generated
  ${tessera_wire_generated_dir}/display_list_generated.h
  ${tessera_wire_generated_dir}/messages_generated.h)
add_custom_command(
  OUTPUT ${tessera_wire_generated}
  COMMAND flatbuffers::flatc --cpp --scoped-enums -o ${tessera_wire_generated_dir}
          -I ${CMAKE_CURRENT_SOURCE_DIR}/schema ${tessera_wire_schemas}
  DEPENDS ${tessera_wire_schemas} flatbuffers::flatc
  COMMENT "Generating C++ from the wire schema"
  VERBATIM)
add_custom_target(tessera_wire_generate DEPENDS ${tessera_wire_generated})

# tessera::wire_schema — the generated headers plus FlatBuffers: private to tessera_wire, and
# used by the tests and the fuzzer to build hostile buffers with the real schema.
add_library(tessera_wire_schema INTERFACE)
add_library(tessera::wire_schema ALIAS tessera_wire_schema)
add_dependencies(tessera_wire_schema tessera_wire_generate)
target_include_directories(tessera_wire_schema INTERFACE ${tessera_wire_generated_dir})
target_link_libraries(tessera_wire_schema INTERFACE flatbuffers::flatbuffers)

add_library(tessera_wire
  src/frame.cpp
  src/sha256.cpp
  src/resource_store.cpp
  src/list_cache.cpp
  src/codec_internal.cpp
  src/messages.cpp
  src/params_codec.cpp
  src/display_list_encode.cpp
  src/display_list_decode.cpp
  src/submit_job.cpp
  src/tile.cpp
)
add_library(tessera::wire ALIAS tessera_wire)
target_include_directories(tessera_wire PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(tessera_wire PUBLIC tessera::wire_types tessera::dl tessera::options
  PRIVATE tessera::wire_schema)
