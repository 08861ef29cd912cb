# libFuzzer targets (STYLE.md: one per decoder family). Built only with clang and TESSERA_FUZZ,
# e.g. through the `fuzz` preset:
#   cmake --preset fuzz && cmake --build build/fuzz --target tessera_wire_fuzz tessera_wire_fuzz_seeds
#   build/fuzz/bin/tessera_wire_fuzz_seeds corpus/ && build/fuzz/bin/tessera_wire_fuzz -max_total_time=60 corpus/
#   build/fuzz/bin/tessera_svg_fuzz -max_total_time=30 svg-corpus/   (seeds: any SVG files)
option(TESSERA_FUZZ "Build the libFuzzer targets (needs clang)" OFF)
if(NOT TESSERA_FUZZ)
  return()
endif()
if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
  message(WARNING "TESSERA_FUZZ is ON but ${CMAKE_CXX_COMPILER_ID} is not clang: no fuzz targets")
  return()
endif()

# Everything is built with ASan + UBSan (TESSERA_SANITIZE, set by the preset); the libraries
# under test also get coverage instrumentation, whose hooks the ASan runtime provides in every
# other executable that links them.
if(NOT "address" IN_LIST TESSERA_SANITIZE)
  message(FATAL_ERROR "TESSERA_FUZZ needs TESSERA_SANITIZE=address;undefined (use the fuzz preset)")
endif()
set(tessera_fuzz_flags -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=all)
foreach(lib tessera_wire tessera_dl tessera_import)
  target_compile_options(${lib} PRIVATE -fsanitize=fuzzer-no-link -fno-sanitize-recover=all)
endforeach()

add_executable(tessera_wire_fuzz wire_fuzz.cpp)
target_compile_options(tessera_wire_fuzz PRIVATE ${tessera_fuzz_flags})
target_link_options(tessera_wire_fuzz PRIVATE ${tessera_fuzz_flags})
target_link_libraries(tessera_wire_fuzz PRIVATE tessera::wire)

# SVG through the SVG front end (seeded by check.sh with the resvg corpus's SVG files).
add_executable(tessera_svg_fuzz svg_fuzz.cpp)
target_compile_options(tessera_svg_fuzz PRIVATE ${tessera_fuzz_flags})
target_link_options(tessera_svg_fuzz PRIVATE ${tessera_fuzz_flags})
target_link_libraries(tessera_svg_fuzz PRIVATE tessera::import)

# Writes a seed corpus of valid inputs (every message type, frame streams, the sample display
# lists), so the fuzzer starts past the FlatBuffers verifier.
add_executable(tessera_wire_fuzz_seeds wire_fuzz_seeds.cpp ../unit/dl/sample_lists.cpp)
target_include_directories(tessera_wire_fuzz_seeds PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/../unit/dl)
target_link_libraries(tessera_wire_fuzz_seeds PRIVATE tessera::wire GTest::gtest)
