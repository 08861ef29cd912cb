# tesserad, the daemon (issue #3): configuration and the scheduling core; listeners,
# sessions and the ops port follow.
add_subdirectory(config)
add_subdirectory(core)
