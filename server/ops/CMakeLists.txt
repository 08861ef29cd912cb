# tessera::server_ops — tesserad's ops HTTP port: /healthz, /readyz, Prometheus /metrics and
# POST /v1/render (display list or document in, PNG out) over Boost.Beast, rendering through the
# scheduler.
find_package(Boost 1.74 REQUIRED)
find_package(prometheus-cpp CONFIG REQUIRED)
find_package(Threads REQUIRED)

add_library(tessera_server_ops
  src/http_responses.cpp
  src/http_session.cpp
  src/metrics_format.cpp
  src/ops_server.cpp
  src/render_call.cpp
  src/render_request.cpp
)
add_library(tessera::server_ops ALIAS tessera_server_ops)
target_include_directories(tessera_server_ops PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(tessera_server_ops
  PUBLIC tessera::server_core tessera::dl Boost::headers Threads::Threads
  PRIVATE tessera::wire tessera::import tessera::imageio prometheus-cpp::core)
