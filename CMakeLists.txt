cmake_minimum_required(VERSION 3.25)
project(tessera VERSION 0.1.0 LANGUAGES C CXX)

# Thin root: options, the shared compile-options target, then one folder per module.
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(TESSERA_WERROR "Treat warnings as errors" OFF)
option(TESSERA_BUILD_TESTS "Build tests, conformance runner and benchmarks" ON)
# The GPU device check (tests/bench/gpu-check.sh): only the display list, the renderers, the GPU
# unit tests and tessera-gpu-check, without OpenImageIO (its dependencies are ~400 MB that the
# device machine lacks and the bundle cannot carry). Encoded (PNG/JPEG/TIFF) images answer
# Unsupported in this build; everything else renders as in the full one.
option(TESSERA_DEVICE_CHECK "Build only what the GPU device check runs" OFF)
if(TESSERA_DEVICE_CHECK)
  set(TESSERA_WITH_OIIO OFF)
else()
  set(TESSERA_WITH_OIIO ON)
endif()
set(TESSERA_SANITIZE "" CACHE STRING "Sanitizers, e.g. address;undefined")
# Test data lives in ../shared beside the checkout (or where TESSERA_SHARED_DIR points); tests
# whose data is missing are reported as skipped.
if(DEFINED ENV{TESSERA_SHARED_DIR})
  set(tessera_shared_default "$ENV{TESSERA_SHARED_DIR}")
else()
  get_filename_component(tessera_shared_default "${CMAKE_SOURCE_DIR}/../shared" ABSOLUTE)
endif()
set(TESSERA_CORPUS_DIR "${tessera_shared_default}/corpus" CACHE PATH "Conformance corpus")
set(TESSERA_SCENES_DIR "${tessera_shared_default}/scenes" CACHE PATH "Benchmark scenes")

find_package(PkgConfig REQUIRED)
find_package(Threads REQUIRED)

# Every Tessera target links this: warnings, -Werror in CI, sanitizers.
add_library(tessera_options INTERFACE)
add_library(tessera::options ALIAS tessera_options)
target_compile_options(tessera_options INTERFACE -Wall -Wextra -Wpedantic -Wno-missing-field-initializers
  $<$<BOOL:${TESSERA_WERROR}>:-Werror>)
if(CMAKE_BUILD_TYPE STREQUAL "Release")
  # x86-64-v3 (AVX2, FMA): every machine this project runs on has it (ENVIRONMENT.md).
  target_compile_options(tessera_options INTERFACE -O3 $<$<STREQUAL:${CMAKE_SYSTEM_PROCESSOR},x86_64>:-march=x86-64-v3>)
endif()
if(TESSERA_SANITIZE)
  string(REPLACE ";" "," tessera_san "${TESSERA_SANITIZE}")
  target_compile_options(tessera_options INTERFACE -fsanitize=${tessera_san} -fno-omit-frame-pointer)
  target_link_options(tessera_options INTERFACE -fsanitize=${tessera_san})
endif()
target_link_libraries(tessera_options INTERFACE Threads::Threads)

add_subdirectory(protocol)
add_subdirectory(renderer)
if(TESSERA_DEVICE_CHECK)
  enable_testing()
  find_package(GTest REQUIRED)
  include(GoogleTest)
  add_subdirectory(tests/reference/device tests/reference)
  add_subdirectory(tests/unit/gpu)
  add_subdirectory(tests/bench/device tests/bench)
  return()
endif()
add_subdirectory(client)
add_subdirectory(server)
if(TESSERA_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
