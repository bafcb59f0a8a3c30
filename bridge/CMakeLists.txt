# bridge: the daemon and its commands. Owns I/O, time, faults and logs.
add_library(lauv_bridge_config STATIC
  config/param_schema.cpp
  config/simulation_config.cpp
  config/bridge_config.cpp
)
target_include_directories(lauv_bridge_config PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(lauv_bridge_config PUBLIC lauv_sim_core lauv_firmware_shim yaml-cpp fmt::fmt)

add_library(lauv_bridge_runtime STATIC
  time/pacer.cpp
  timing/latency_histogram.cpp
  transport/socketcan_link.cpp
  transport/serial_link.cpp
  transport/byte_pacer.cpp
  logging/run_folder.cpp
  logging/log_file.cpp
  logging/run_logs.cpp
  logging/serial_traffic_log.cpp
  runtime/hil_runner.cpp
  runtime/serial_port_runtime.cpp
  runtime/serial_devices.cpp
)
target_include_directories(lauv_bridge_runtime PUBLIC ${CMAKE_CURRENT_SOURCE_DIR} ${CMAKE_CURRENT_SOURCE_DIR}/logging)
target_link_libraries(lauv_bridge_runtime PUBLIC lauv_bridge_config lauv_firmware_shim Boost::headers nlohmann_json::nlohmann_json)

add_library(lauv_bridge_commands STATIC
  commands/trim_command.cpp
  commands/sim_command.cpp
  commands/config_command.cpp
  commands/run_command.cpp
)
target_include_directories(lauv_bridge_commands PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(lauv_bridge_commands PUBLIC lauv_bridge_config lauv_bridge_runtime CLI11::CLI11 nlohmann_json::nlohmann_json)

add_executable(lauv-hil main.cpp)
target_link_libraries(lauv-hil PRIVATE lauv_bridge_commands)
