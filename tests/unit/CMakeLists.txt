
add_subdirectory(imageio)
add_subdirectory(cpu)
add_subdirectory(cli)
add_subdirectory(dl)
add_subdirectory(common)
add_subdirectory(import)
add_subdirectory(server_config)
add_subdirectory(server)
