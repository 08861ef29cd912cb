# tessera::wire_types — the in-memory job parameters (header only), shared by the wire codec and
# the server core.
add_library(tessera_wire_types INTERFACE)
add_library(tessera::wire_types ALIAS tessera_wire_types)
target_include_directories(tessera_wire_types INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(tessera_wire_types INTERFACE tessera::dl tessera::render_api)
