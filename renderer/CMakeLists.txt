add_subdirectory(api)
add_subdirectory(common)
add_subdirectory(cpu)
add_subdirectory(backends)
