# tessera-gpu-check: the device check's bench and GPU-vs-CPU comparison over JSON display lists
# (tests/bench/gpu-check.sh). Built in the normal tree too, with a smoke test on llvmpipe, so the
# device build never rots.
# timing_stats.cpp is compiled in (tessera::bench itself needs the importer and Cairo).
add_executable(tessera-gpu-check gpu_check_main.cpp ../src/timing_stats.cpp)
target_include_directories(tessera-gpu-check PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/../include)
target_link_libraries(tessera-gpu-check PRIVATE tessera::render_backends tessera::dl
  tessera::imagecompare tessera::options)

if(NOT TESSERA_DEVICE_CHECK)
  set(manifest ${CMAKE_CURRENT_BINARY_DIR}/smoke_manifest.tsv)
  file(WRITE ${manifest} "sample\t${CMAKE_SOURCE_DIR}/deploy/samples/sample.json\t160\t120\n")
  add_test(NAME bench.gpu_check.compare
    COMMAND tessera-gpu-check compare --manifest ${manifest} --device software --samples 4)
  add_test(NAME bench.gpu_check.bench
    COMMAND tessera-gpu-check bench --list ${CMAKE_SOURCE_DIR}/deploy/samples/sample.json
      --width 160 --height 120 --iterations 2 --device software --samples 4 --tile 256)
  set_tests_properties(bench.gpu_check.compare PROPERTIES LABELS gpu
    PASS_REGULAR_EXPRESSION "1 passed, 0 failed")
  set_tests_properties(bench.gpu_check.bench PROPERTIES LABELS gpu
    PASS_REGULAR_EXPRESSION "\"backend\":\"gpu\".*median_ms")
endif()
