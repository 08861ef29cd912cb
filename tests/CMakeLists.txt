find_package(GTest REQUIRED)
include(GoogleTest)

# A test that cannot run here (its data is missing) is registered as skipped, with the reason,
# rather than silently left out or failing.
function(tessera_add_skipped_test name reason)
  add_test(NAME ${name} COMMAND sh -c "echo 'skipped: ${reason}'; exit 77")
  set_tests_properties(${name} PROPERTIES SKIP_RETURN_CODE 77)
endfunction()
add_subdirectory(unit)
add_subdirectory(conformance)
add_subdirectory(reference)
add_subdirectory(bench)
add_subdirectory(fuzz)
add_subdirectory(integration)
