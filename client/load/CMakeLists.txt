# tessera::load — the load generator's library (options, runner, report); `tessera-load` — its
# thin main. Scenes are imported once, on the client; no renderer is linked.
find_package(CLI11 CONFIG REQUIRED)
find_package(nlohmann_json REQUIRED)

add_library(tessera_load
  src/load_options.cpp
  src/load_report.cpp
  src/load_runner.cpp
  src/load_main.cpp
)
add_library(tessera::load ALIAS tessera_load)
target_include_directories(tessera_load PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(tessera_load PUBLIC tessera::client tessera::dl
  PRIVATE tessera::import CLI11::CLI11 nlohmann_json::nlohmann_json tessera::options)

add_executable(tessera-load src/main.cpp)
target_link_libraries(tessera-load PRIVATE tessera::load tessera::options)
