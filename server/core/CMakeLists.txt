# tessera::server_core — the daemon's scheduling core: job planning, bounded per-class queues with
# tile-by-tile fairness, worker threads with GPU → CPU fallback, cancel, deadlines, drain,
# metrics. No sockets and no wire format here.
add_library(tessera_server_core
  src/buffer_pool.cpp
  src/job_plan.cpp
  src/job_queue.cpp
  src/prepared_cache.cpp
  src/renderer_factory.cpp
  src/scheduler.cpp
  src/scheduler_threads.cpp
  src/scheduler_metrics.cpp
  src/thread_name.cpp
)
add_library(tessera::server_core ALIAS tessera_server_core)
target_include_directories(tessera_server_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(tessera_server_core
  PUBLIC tessera::wire_types tessera::render_api tessera::render_backends tessera::dl
  PRIVATE tessera::render_common)
