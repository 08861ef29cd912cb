# tesserad, the daemon: configuration, the scheduling core, the ops HTTP port, and the daemon
# itself (listeners, sessions, main).
add_subdirectory(config)
add_subdirectory(core)
add_subdirectory(ops)
add_subdirectory(daemon)
