# tessera::server_daemon — tesserad's sockets: Unix and TCP listeners, one session per
# connection (handshake, jobs, uploads, cancel, ping, drain), systemd readiness and watchdog,
# signals, JSON logs. Rendering stays on the scheduler's workers; the I/O threads only frame,
# decode and write. `tesserad` is a thin main over it.
find_package(Boost 1.74 REQUIRED)
find_package(spdlog CONFIG REQUIRED)
pkg_check_modules(tessera_systemd REQUIRED IMPORTED_TARGET libsystemd)

add_library(tessera_server_daemon
  src/daemon.cpp
  src/daemon_shutdown.cpp
  src/daemon_log.cpp
  src/listener.cpp
  src/session.cpp
  src/session_jobs.cpp
  src/systemd_notify.cpp
)
add_library(tessera::server_daemon ALIAS tessera_server_daemon)
target_include_directories(tessera_server_daemon PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include
  PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(tessera_server_daemon
  PUBLIC tessera::server_config tessera::server_core tessera::server_ops tessera::wire
    tessera::options Boost::headers
  PRIVATE spdlog::spdlog PkgConfig::tessera_systemd)

add_executable(tesserad src/tesserad_main.cpp)
target_link_libraries(tesserad PRIVATE tessera::server_daemon)
install(TARGETS tesserad RUNTIME DESTINATION bin)
