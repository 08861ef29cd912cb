# Reference renderers and image comparison: tessera_imagecompare (the comparison math the
# conformance runner shares), tessera-imgdiff, tessera-rsvg-ref (librsvg), and the acceptance
# tests acceptance.librsvg.<scene> that compare `tessera render` with librsvg.

add_library(tessera_imagecompare STATIC image_compare.cpp)
add_library(tessera::imagecompare ALIAS tessera_imagecompare)
target_include_directories(tessera_imagecompare PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(tessera_imagecompare PUBLIC tessera::render_api tessera::options)

add_executable(tessera-imagecompare-tests image_compare_test.cpp)
target_link_libraries(tessera-imagecompare-tests PRIVATE tessera::imagecompare GTest::gtest_main)
gtest_discover_tests(tessera-imagecompare-tests TEST_PREFIX "unit.imagecompare.")

if(TARGET tessera::imageio)
  add_executable(tessera-imgdiff imgdiff_main.cpp)
  target_link_libraries(tessera-imgdiff PRIVATE tessera::imagecompare tessera::imageio)
else()
  message(STATUS "tessera-imgdiff not built: target tessera::imageio does not exist yet")
endif()

pkg_check_modules(TESSERA_RSVG IMPORTED_TARGET librsvg-2.0 cairo)
if(TESSERA_RSVG_FOUND)
  add_executable(tessera-rsvg-ref rsvg_ref_main.cpp)
  target_link_libraries(tessera-rsvg-ref PRIVATE PkgConfig::TESSERA_RSVG tessera::options)
else()
  message(STATUS "tessera-rsvg-ref not built: librsvg-2.0 / cairo not found (librsvg2-dev)")
endif()

# acceptance.librsvg.<scene>: `tessera render` at 1920×1080 vs librsvg, over white; pass iff
# mean |Δ| <= 1/255 and <= 0.5% of pixels over 32/255 (compare_scene.sh holds the limits).
if(TARGET tessera_exe AND TARGET tessera-imgdiff AND TARGET tessera-rsvg-ref)
  foreach(scene tiger boston mcseem2)
    if(NOT EXISTS "${TESSERA_SCENES_DIR}/${scene}.svg")
      tessera_add_skipped_test(acceptance.librsvg.${scene} "no ${TESSERA_SCENES_DIR}/${scene}.svg")
      continue()
    endif()
    add_test(NAME acceptance.librsvg.${scene}
      COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/compare_scene.sh
        $<TARGET_FILE:tessera_exe> $<TARGET_FILE:tessera-rsvg-ref> $<TARGET_FILE:tessera-imgdiff>
        ${TESSERA_SCENES_DIR}/${scene}.svg ${CMAKE_CURRENT_BINARY_DIR}/acceptance 1920 1080)
    set_tests_properties(acceptance.librsvg.${scene} PROPERTIES LABELS "acceptance" TIMEOUT 300)
  endforeach()
else()
  message(STATUS "acceptance.librsvg.* not added: needs targets tessera_exe, tessera-imgdiff and "
                 "tessera-rsvg-ref")
endif()
