# The GPU backend on llvmpipe (EGL surfaceless): every test compares with the CPU reference.
add_executable(tessera_gpu_tests gpu_test.cpp gpu_transparency_test.cpp)
target_link_libraries(tessera_gpu_tests PRIVATE tessera::render_gpu tessera::render_cpu tessera::dl
  tessera::imagecompare
  GTest::gtest_main)
gtest_discover_tests(tessera_gpu_tests PROPERTIES LABELS gpu RESOURCE_LOCK llvmpipe)
# render_helpers.h (small display lists) is shared with the CPU tests.
target_include_directories(tessera_gpu_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/../cpu)
