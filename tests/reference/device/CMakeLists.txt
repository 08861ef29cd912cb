# The device check's view of tests/reference: gpu_compare.h only (header-only; no librsvg,
# no image files).
add_library(tessera_imagecompare INTERFACE)
add_library(tessera::imagecompare ALIAS tessera_imagecompare)
target_include_directories(tessera_imagecompare INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/..)
