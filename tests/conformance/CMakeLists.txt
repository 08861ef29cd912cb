# Conformance: tessera-conformance renders corpus cases (resvg, PDFium pixel tests, pdf.js test
# PDFs) and compares them with their expected images (pdfjs: Ghostscript's and MuPDF's renders). Tolerances and known failures are data files in this folder.

# tessera_imagecompare comes from ../reference, which is added after this folder: it is linked
# by its plain name, which CMake resolves when it generates.
if(NOT (TARGET tessera::import AND TARGET tessera::imageio AND TARGET tessera::render_backends))
  message(STATUS "tessera-conformance not built: needs tessera::import, tessera::imageio and "
                 "tessera::render_backends")
  return()
endif()

find_package(nlohmann_json REQUIRED)

add_library(tessera_conformance STATIC
  case_discovery.cpp
  case_runner.cpp
  conformance_run.cpp
  expectation_tables.cpp
  reference_judging.cpp
  reference_renders.cpp
  run_report.cpp
  runner_options.cpp
  subprocess.cpp
)
target_include_directories(tessera_conformance PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(tessera_conformance
  PUBLIC tessera_imagecompare tessera::import tessera::render_backends tessera::options
  PRIVATE tessera::imageio nlohmann_json::nlohmann_json)
target_compile_definitions(tessera_conformance PRIVATE
  TESSERA_CONFORMANCE_DEFAULT_CORPUS="${TESSERA_CORPUS_DIR}"
  TESSERA_CONFORMANCE_DEFAULT_TOLERANCES="${CMAKE_CURRENT_SOURCE_DIR}/tolerances.tsv")

add_executable(tessera-conformance conformance_main.cpp)
target_link_libraries(tessera-conformance PRIVATE tessera_conformance)

add_executable(tessera-conformance-tests conformance_runner_test.cpp)
target_link_libraries(tessera-conformance-tests PRIVATE tessera_conformance GTest::gtest_main)
target_compile_definitions(tessera-conformance-tests PRIVATE
  TESSERA_TEST_CORPUS="${TESSERA_CORPUS_DIR}")
gtest_discover_tests(tessera-conformance-tests TEST_PREFIX "unit.conformance.")

# tessera-separations: CMYK + spot separations (NChannel output of the CPU backend) against
# Ghostscript's tiffsep, per separation_cases.tsv, known failures in separation_known_failures.tsv.
if(TARGET tessera::cli AND TARGET tessera::render_common)
  add_library(tessera_separations STATIC separation_compare.cpp separation_run.cpp)
  target_link_libraries(tessera_separations
    PUBLIC tessera_conformance tessera::imageio
    PRIVATE tessera::cli tessera::render_common tessera::render_backends
      nlohmann_json::nlohmann_json)
  target_compile_definitions(tessera_separations PRIVATE
    TESSERA_SEPARATIONS_DEFAULT_CORPUS="${TESSERA_CORPUS_DIR}"
    TESSERA_SEPARATIONS_DEFAULT_CASES="${CMAKE_CURRENT_SOURCE_DIR}/separation_cases.tsv"
    TESSERA_SEPARATIONS_DEFAULT_KNOWN_FAILURES="${CMAKE_CURRENT_SOURCE_DIR}/separation_known_failures.tsv"
    TESSERA_SEPARATIONS_DEFAULT_WORK="${CMAKE_CURRENT_BINARY_DIR}/separations-work")

  add_executable(tessera-separations separations_main.cpp)
  target_link_libraries(tessera-separations PRIVATE tessera_separations)

  add_executable(tessera-separations-tests separation_compare_test.cpp)
  target_link_libraries(tessera-separations-tests PRIVATE tessera_separations GTest::gtest_main)
  target_compile_definitions(tessera-separations-tests PRIVATE
    TESSERA_TEST_CORPUS="${TESSERA_CORPUS_DIR}"
    TESSERA_SEPARATION_CASES="${CMAKE_CURRENT_SOURCE_DIR}/separation_cases.tsv")
  gtest_discover_tests(tessera-separations-tests TEST_PREFIX "unit.conformance.separations.")

  find_program(TESSERA_GS_EXECUTABLE gs DOC "Ghostscript, the reference of conformance.separations")
  if(NOT TESSERA_GS_EXECUTABLE)
    message(WARNING "conformance.separations skipped: no gs (Ghostscript) on PATH")
    tessera_add_skipped_test(conformance.separations
      "no gs (Ghostscript, Debian package ghostscript) found at configure time")
  elseif(NOT EXISTS "${TESSERA_CORPUS_DIR}/ghostscript-examples" OR
         NOT EXISTS "${TESSERA_CORPUS_DIR}/pdfjs/pdfs")
    message(WARNING "conformance.separations skipped: no corpus at TESSERA_CORPUS_DIR=${TESSERA_CORPUS_DIR}")
    tessera_add_skipped_test(conformance.separations
      "no corpus (ghostscript-examples/, pdfjs/pdfs/) at ${TESSERA_CORPUS_DIR}")
  else()
    add_test(NAME conformance.separations
      COMMAND tessera-separations --corpus ${TESSERA_CORPUS_DIR} --gs ${TESSERA_GS_EXECUTABLE}
        --cases ${CMAKE_CURRENT_SOURCE_DIR}/separation_cases.tsv
        --known-failures ${CMAKE_CURRENT_SOURCE_DIR}/separation_known_failures.tsv
        --work ${CMAKE_CURRENT_BINARY_DIR}/separations-work
        --json ${CMAKE_CURRENT_BINARY_DIR}/conformance-separations.json
        --jobs 2 --strict)
    # Issue #6: transparency documents (blend modes, knockout, non-isolated groups) in CMYK.
    add_test(NAME conformance.separations.transparency
      COMMAND tessera-separations --corpus ${TESSERA_CORPUS_DIR} --gs ${TESSERA_GS_EXECUTABLE}
        --cases ${CMAKE_CURRENT_SOURCE_DIR}/separation_transparency_cases.tsv
        --known-failures ${CMAKE_CURRENT_SOURCE_DIR}/separation_transparency_known_failures.tsv
        --work ${CMAKE_CURRENT_BINARY_DIR}/separations-transparency-work
        --json ${CMAKE_CURRENT_BINARY_DIR}/conformance-separations-transparency.json
        --jobs 2 --strict)
    set_tests_properties(conformance.separations.transparency PROPERTIES
      LABELS "conformance" TIMEOUT 300)
  endif()
  set_tests_properties(conformance.separations PROPERTIES LABELS "conformance" TIMEOUT 300)
else()
  message(STATUS "tessera-separations not built: needs tessera::cli and tessera::render_common")
endif()

set(tessera_conformance_args
  --corpus ${TESSERA_CORPUS_DIR}
  --tolerances ${CMAKE_CURRENT_SOURCE_DIR}/tolerances.tsv
  --known-failures ${CMAKE_CURRENT_SOURCE_DIR}/known_failures.tsv
  --backend cpu --jobs 2)

# pdfjs: the transparency, pattern and overprint files of pdf.js's test PDFs, judged by gs and
# mutool (found on PATH at run time; here only to skip the test where either is missing).
find_program(TESSERA_GS_EXECUTABLE gs DOC "Ghostscript, the reference of conformance.separations")
find_program(TESSERA_MUTOOL_EXECUTABLE mutool
  DOC "MuPDF's mutool (Debian package mupdf-tools), a reference of conformance.pdfjs")
if(NOT TESSERA_GS_EXECUTABLE OR NOT TESSERA_MUTOOL_EXECUTABLE)
  message(WARNING "conformance.pdfjs skipped: no gs or no mutool on PATH")
  tessera_add_skipped_test(conformance.pdfjs
    "no gs (Debian package ghostscript) or no mutool (mupdf-tools) found at configure time")
elseif(NOT EXISTS "${TESSERA_CORPUS_DIR}/pdfjs/pdfs")
  message(WARNING "conformance.pdfjs skipped: no corpus at TESSERA_CORPUS_DIR=${TESSERA_CORPUS_DIR}")
  tessera_add_skipped_test(conformance.pdfjs "no corpus (pdfjs/pdfs/) at ${TESSERA_CORPUS_DIR}")
else()
  # The reference renders are cached in out-pdfjs/references between runs.
  add_test(NAME conformance.pdfjs
    COMMAND tessera-conformance --suite pdfjs ${tessera_conformance_args}
      --include-from ${CMAKE_CURRENT_SOURCE_DIR}/pdfjs_transparency.txt
      --out ${CMAKE_CURRENT_BINARY_DIR}/out-pdfjs
      --json ${CMAKE_CURRENT_BINARY_DIR}/conformance-pdfjs.json)
endif()
# pdf-differences: the PDF Association's edge cases (ColorBurn/ColorDodge, atomic fill and
# stroke under transparency, dashes, caps, indexed colors, ...), whose screenshots are no pixel
# references: judged by gs and mutool as pdfjs is.
if(TESSERA_GS_EXECUTABLE AND TESSERA_MUTOOL_EXECUTABLE
   AND EXISTS "${TESSERA_CORPUS_DIR}/pdf-differences")
  add_test(NAME conformance.pdf-differences
    COMMAND tessera-conformance --suite pdf-differences ${tessera_conformance_args}
      --out ${CMAKE_CURRENT_BINARY_DIR}/out-pdf-differences
      --json ${CMAKE_CURRENT_BINARY_DIR}/conformance-pdf-differences.json)
else()
  tessera_add_skipped_test(conformance.pdf-differences
    "no gs or mutool, or no corpus (pdf-differences/) at ${TESSERA_CORPUS_DIR}")
endif()
set_tests_properties(conformance.pdfjs conformance.pdf-differences PROPERTIES LABELS "conformance"
  TIMEOUT 600)

if(NOT EXISTS "${TESSERA_CORPUS_DIR}/resvg/tests" OR NOT EXISTS "${TESSERA_CORPUS_DIR}/pdfium-pixel")
  message(WARNING "conformance tests skipped: no corpus at TESSERA_CORPUS_DIR=${TESSERA_CORPUS_DIR}")
  tessera_add_skipped_test(conformance.resvg "no corpus at ${TESSERA_CORPUS_DIR}")
  tessera_add_skipped_test(conformance.pdfium "no corpus at ${TESSERA_CORPUS_DIR}")
  return()
endif()

add_test(NAME conformance.resvg
  COMMAND tessera-conformance --suite resvg ${tessera_conformance_args}
    --include "shapes/*" "structure/*" "painting/*" "paint-servers/*" "masking/*"
    --out ${CMAKE_CURRENT_BINARY_DIR}/out-resvg
    --json ${CMAKE_CURRENT_BINARY_DIR}/conformance-resvg.json)

add_test(NAME conformance.pdfium
  COMMAND tessera-conformance --suite pdfium ${tessera_conformance_args}
    --include-from ${CMAKE_CURRENT_SOURCE_DIR}/pdfium_paths.txt
    --include-from ${CMAKE_CURRENT_SOURCE_DIR}/pdfium_transparency.txt
    --out ${CMAKE_CURRENT_BINARY_DIR}/out-pdfium
    --json ${CMAKE_CURRENT_BINARY_DIR}/conformance-pdfium.json)

set_tests_properties(conformance.resvg conformance.pdfium PROPERTIES LABELS "conformance" TIMEOUT 300)

# The GPU backend (llvmpipe here) against the CPU reference, on the same cases and more, in RGB
# and CMYK: every case either matches outside edge pixels or is excluded with the construct the
# GPU does not draw yet.
set(tessera_conformance_gpu_args
  --corpus ${TESSERA_CORPUS_DIR}
  --tolerances ${CMAKE_CURRENT_SOURCE_DIR}/gpu_tolerances.tsv
  --known-failures ${CMAKE_CURRENT_SOURCE_DIR}/gpu_known_failures.tsv
  --backend gpu --against cpu --nchannel --jobs 2)
add_test(NAME conformance.gpu.resvg
  COMMAND tessera-conformance --suite resvg ${tessera_conformance_gpu_args}
    --include "shapes/*" "structure/*" "painting/*" "paint-servers/*" "masking/*"
    --out ${CMAKE_CURRENT_BINARY_DIR}/out-gpu-resvg
    --json ${CMAKE_CURRENT_BINARY_DIR}/conformance-gpu-resvg.json)
add_test(NAME conformance.gpu.pdfium
  COMMAND tessera-conformance --suite pdfium ${tessera_conformance_gpu_args}
    --include-from ${CMAKE_CURRENT_SOURCE_DIR}/pdfium_paths.txt
    --include-from ${CMAKE_CURRENT_SOURCE_DIR}/pdfium_transparency.txt
    --out ${CMAKE_CURRENT_BINARY_DIR}/out-gpu-pdfium
    --json ${CMAKE_CURRENT_BINARY_DIR}/conformance-gpu-pdfium.json)
set_tests_properties(conformance.gpu.resvg conformance.gpu.pdfium PROPERTIES
  LABELS "conformance;gpu" TIMEOUT 600
  # conformance.gpu.resvg crashed once in about twenty runs, only while other llvmpipe tests ran
  # beside it (not reproduced alone or in a loop beside tessera_gpu_tests): the GL tests take
  # turns.
  RESOURCE_LOCK llvmpipe)
