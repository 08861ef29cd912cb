# Integration tests: a real tesserad, real clients (tessera render --server, tessera-load, curl)
# over real sockets. Each script starts and stops its own daemon on a socket in its scratch
# folder, so the tests can run in parallel.
foreach(test concurrent_clients http sigterm_under_load busy_and_memory)
  add_test(NAME integration.${test}
    COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/${test}.sh ${CMAKE_BINARY_DIR}/bin
      ${CMAKE_SOURCE_DIR}/deploy/samples ${CMAKE_CURRENT_BINARY_DIR}/${test})
  set_tests_properties(integration.${test} PROPERTIES LABELS "integration" TIMEOUT 120)
endforeach()
