add_subdirectory(import)
add_subdirectory(imageio)
add_subdirectory(cli)
