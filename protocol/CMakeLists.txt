# tessera::dl — the display-list model, builder, validator, limits and JSON text form.
find_package(nlohmann_json REQUIRED)

add_library(tessera_dl
  src/status.cpp
  src/builder.cpp
  src/names.cpp
  src/validate.cpp
  src/validate_color.cpp
  src/validate_resources.cpp
  src/validate_shading.cpp
  src/validate_commands.cpp
  src/base64.cpp
  src/json_text_writer.cpp
  src/json_object_reader.cpp
  src/json_read.cpp
  src/json_read_resources.cpp
  src/json_write.cpp
  src/json_write_resources.cpp
)
add_library(tessera::dl ALIAS tessera_dl)
target_include_directories(tessera_dl PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(tessera_dl PUBLIC tessera::options PRIVATE nlohmann_json::nlohmann_json)
# OpenImageIO reads the headers of encoded images (encoded_image_header.cpp) so the validator
# checks their sizes before anything decodes them; private: no OIIO type is in a public header.
# Without it (TESSERA_DEVICE_CHECK) encoded images are kUnsupported.
if(TESSERA_WITH_OIIO)
  pkg_check_modules(OIIO REQUIRED IMPORTED_TARGET OpenImageIO)
  target_sources(tessera_dl PRIVATE src/encoded_image_header.cpp)
  target_link_libraries(tessera_dl PRIVATE PkgConfig::OIIO)
else()
  target_sources(tessera_dl PRIVATE src/encoded_image_header_without_oiio.cpp)
endif()
if(NOT TESSERA_DEVICE_CHECK)
  add_subdirectory(wire)
endif()
