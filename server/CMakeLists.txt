# tesserad, the daemon (issue #3): configuration first; the scheduling core, listeners,
# sessions and the ops port follow.
add_subdirectory(config)
