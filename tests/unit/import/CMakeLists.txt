add_executable(tessera_import_tests
  importer_svg_test.cpp
  importer_pdf_test.cpp
  importer_paint_test.cpp
  importer_color_test.cpp
  tint_sampler_test.cpp
  importer_errors_test.cpp
  importer_svg_hostile_test.cpp
  test_pdf.cpp
)
target_link_libraries(tessera_import_tests PRIVATE tessera::import tessera::dl tessera::options
  GTest::gtest_main)
target_compile_definitions(tessera_import_tests PRIVATE
  TESSERA_CORPUS_DIR="${TESSERA_CORPUS_DIR}" TESSERA_SCENES_DIR="${TESSERA_SCENES_DIR}")
# svg_repair_test and tint_sampler_test need the importer's internal headers.
target_include_directories(tessera_import_tests PRIVATE ${CMAKE_SOURCE_DIR}/client/import/src)
gtest_discover_tests(tessera_import_tests)
