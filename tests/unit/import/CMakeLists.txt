add_executable(tessera_import_tests
  importer_svg_test.cpp
  svg_css_test.cpp
  svg_frontend_test.cpp
  importer_pdf_test.cpp
  importer_paint_test.cpp
  importer_jpx_test.cpp
  importer_color_test.cpp
  tint_sampler_test.cpp
  importer_errors_test.cpp
  importer_svg_hostile_test.cpp
  importer_patch_mesh_test.cpp
  patch_mesh_decoder_test.cpp
  shading_converter_test.cpp
  test_pdf.cpp
)
target_link_libraries(tessera_import_tests PRIVATE tessera::import tessera::dl tessera::options z
  PkgConfig::OPENJP2
  GTest::gtest_main)
target_compile_definitions(tessera_import_tests PRIVATE
  TESSERA_CORPUS_DIR="${TESSERA_CORPUS_DIR}" TESSERA_SCENES_DIR="${TESSERA_SCENES_DIR}")
# svg_repair_test, tint_sampler_test, patch_mesh_decoder_test and shading_converter_test need
# the importer's internal headers; shading_converter_test includes MuPDF's as the importer does.
target_include_directories(tessera_import_tests PRIVATE ${CMAKE_SOURCE_DIR}/client/import/src)
target_include_directories(tessera_import_tests SYSTEM PRIVATE ${TESSERA_MUPDF_INCLUDE_DIR})
target_compile_definitions(tessera_import_tests PRIVATE FZ_ENABLE_ICC=0)
gtest_discover_tests(tessera_import_tests)
