
add_subdirectory(imageio)
add_subdirectory(cpu)
