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
  src/codec_load.cpp
  src/encoded_image_header.cpp
)
add_library(tessera::dl ALIAS tessera_dl)
target_include_directories(tessera_dl PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(tessera_dl PUBLIC tessera::options PRIVATE nlohmann_json::nlohmann_json)
# Encoded images are read and written through the codec module (tessera/codec/codec.h), loaded
# on first use: tessera_dl links only libdl for it. Its headers are read so the validator checks
# their sizes before anything decodes them. Without OpenImageIO (TESSERA_DEVICE_CHECK) there is
# no module and codecs() answers kUnsupported.
target_link_libraries(tessera_dl PRIVATE ${CMAKE_DL_LIBS})
if(TESSERA_WITH_OIIO)
  add_subdirectory(codec_oiio)
  # Anything that links tessera_dl may load the module: build it with them.
  add_dependencies(tessera_dl tessera_codec_oiio)
  target_compile_definitions(tessera_dl PRIVATE
    TESSERA_CODEC_MODULE_BUILD_PATH="$<TARGET_FILE:tessera_codec_oiio>")
endif()
if(NOT TESSERA_DEVICE_CHECK)
  add_subdirectory(wire)
endif()
