# bridge: the daemon and its commands. Owns I/O, time, faults and logs.
# Every YAML file read through one guard (size cap, no aliases) and typed by one rule (the YAML 1.2
# core schema): the config loaders, the scenario loader and `lauv-hil ctl`.
add_library(lauv_yaml_guard STATIC config/yaml_guard.cpp config/yaml_core_schema.cpp)
target_include_directories(lauv_yaml_guard PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(lauv_yaml_guard PUBLIC yaml-cpp)

# Outside bytes made safe for logs and JSON (every log and reply goes through it), and the
# log files with their writer thread.
find_package(Threads REQUIRED)
add_library(lauv_bridge_text STATIC logging/log_text.cpp logging/log_file.cpp logging/log_writer.cpp logging/stamp_order_window.cpp)
target_include_directories(lauv_bridge_text PUBLIC ${CMAKE_CURRENT_SOURCE_DIR} ${CMAKE_CURRENT_SOURCE_DIR}/logging)
target_link_libraries(lauv_bridge_text PUBLIC nlohmann_json::nlohmann_json fmt::fmt Threads::Threads)

# Where the shipped files are found when the user names none (checkout, $LAUV_HIL_DATA, install
# prefix, the build's source tree): the daemon and the on-board demo.
add_library(lauv_data_paths STATIC config/data_paths.cpp)
target_include_directories(lauv_data_paths PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(lauv_data_paths PRIVATE fmt::fmt)
# The build's binaries (in bin/) find the source tree through this marker beside bin/, not a compiled-in path.
file(CONFIGURE OUTPUT ${PROJECT_BINARY_DIR}/share/lauv-hil-source-tree CONTENT "${PROJECT_SOURCE_DIR}\n")

# The CAN bus's timing in virtual time: arbitration, per-node transmit queues, exact frame times.
add_library(lauv_can_bus STATIC bus/can_bus_model.cpp)
target_include_directories(lauv_can_bus PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(lauv_can_bus PUBLIC lauv_can_defs)

add_library(lauv_bridge_config STATIC
  config/param_schema.cpp
  config/simulation_config.cpp
  config/bridge_config.cpp
  config/world_config.cpp
  config/runtime_dir.cpp
  config/geomagnetic_field.cpp
  config/device_wiring.cpp
  devices/device_registry.cpp
  devices/device_table.cpp
)
target_include_directories(lauv_bridge_config PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(lauv_bridge_config PUBLIC lauv_sim_core lauv_firmware_shim lauv_yaml_guard lauv_data_paths yaml-cpp fmt::fmt
  PRIVATE PkgConfig::GEOGRAPHICLIB)
# The World Magnetic Model as GeographicLib reads it, made from NOAA's coefficient file.
set(LAUV_MAGNETIC_MODEL_DIR ${PROJECT_BINARY_DIR}/share/magnetic)
add_custom_command(
  OUTPUT ${LAUV_MAGNETIC_MODEL_DIR}/wmm2025.wmm ${LAUV_MAGNETIC_MODEL_DIR}/wmm2025.wmm.cof
  COMMAND ${CMAKE_COMMAND} -E make_directory ${LAUV_MAGNETIC_MODEL_DIR}
  COMMAND wmm-convert ${PROJECT_SOURCE_DIR}/config/magnetic/WMM2025.COF ${LAUV_MAGNETIC_MODEL_DIR} wmm2025
  DEPENDS wmm-convert ${PROJECT_SOURCE_DIR}/config/magnetic/WMM2025.COF
  COMMENT "Converting the World Magnetic Model 2025 for GeographicLib")
add_custom_target(lauv_magnetic_model ALL
  DEPENDS ${LAUV_MAGNETIC_MODEL_DIR}/wmm2025.wmm ${LAUV_MAGNETIC_MODEL_DIR}/wmm2025.wmm.cof)
add_dependencies(lauv_bridge_config lauv_magnetic_model)

add_library(lauv_bridge_runtime STATIC
  time/clock.cpp
  time/clock_step_watch.cpp
  time/realtime_setup.cpp
  timing/latency_histogram.cpp
  timing/timing_report.cpp
  timing/step_timing_recorder.cpp
  transport/socketcan_link.cpp
  transport/can_interface_info.cpp
  transport/can_controller_state.cpp
  transport/serial_link.cpp
  transport/byte_pacer.cpp
  logging/run_folder.cpp
  logging/private_folder.cpp
  logging/run_logs.cpp
  logging/can_pcap_log.cpp
  logging/pcapng_blocks.cpp
  logging/serial_traffic_log.cpp
  logging/fault_mark_log.cpp
  logging/world_logs.cpp
  faults/condition.cpp
  faults/scenario_loader.cpp
  faults/fault_kind_table.cpp
  faults/fault_engine.cpp
  faults/fault_limits.cpp
  faults/fault_physics.cpp
  faults/fault_effects_can.cpp
  faults/fault_effects_serial.cpp
  faults/fault_effects_device.cpp
  runtime/hil_runner.cpp
  runtime/acoustic_exchange.cpp
  runtime/behind_real_time.cpp
  runtime/contact_watch.cpp
  runtime/solver_message_report.cpp
  runtime/run_paths.cpp
  runtime/vehicle_runner.cpp
  runtime/vehicle_report.cpp
  runtime/vehicle_control.cpp
  runtime/can_bus_runtime.cpp
  runtime/can_bus_timing.cpp
  runtime/run_report.cpp
  runtime/terminal_line.cpp
  runtime/runner_control.cpp
  runtime/runner_web.cpp
  runtime/run_lifecycle.cpp
  runtime/serial_port_runtime.cpp
  runtime/event_rate_limiter.cpp
  runtime/serial_devices.cpp
  runtime/replay_schedule.cpp
  runtime/replayed_actuators.cpp
)
target_include_directories(lauv_bridge_runtime PUBLIC ${CMAKE_CURRENT_SOURCE_DIR} ${CMAKE_CURRENT_SOURCE_DIR}/logging)
target_link_libraries(lauv_bridge_runtime PUBLIC lauv_bridge_config lauv_firmware_shim lauv_can_bus Boost::headers nlohmann_json::nlohmann_json PRIVATE lauv_version)

# The jitter analysis (`lauv-hil jitter`): candump captures and the bridge's timing files.
add_library(lauv_bridge_analysis STATIC
  analysis/capture.cpp
  analysis/pcap_capture.cpp
  analysis/period_statistics.cpp
  analysis/bus_load.cpp
  analysis/can_response_time.cpp
  analysis/bus_response_view.cpp
  analysis/pair_latency.cpp
  analysis/capture_analysis.cpp
  analysis/capture_report_output.cpp
  analysis/timing_file.cpp
  analysis/period_plots.cpp
)
target_include_directories(lauv_bridge_analysis PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(lauv_bridge_analysis PUBLIC lauv_can_defs lauv_data_paths fmt::fmt nlohmann_json::nlohmann_json)

# The live control socket: the daemon's server and the `lauv-hil ctl` client.
add_library(lauv_bridge_control STATIC
  control/control_protocol.cpp
  control/line_framer.cpp
  control/control_session.cpp
  control/unix_socket_file.cpp
  control/loopback_address.cpp
  control/control_server.cpp
  control/control_client.cpp
  control/yaml_to_json.cpp
  control/ctl_request.cpp
)
target_include_directories(lauv_bridge_control PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(lauv_bridge_control PUBLIC lauv_bridge_text Boost::headers nlohmann_json::nlohmann_json lauv_yaml_guard yaml-cpp fmt::fmt)

# The live view (`run --web`): HTTP + WebSocket on the daemon's loop (Boost.Beast), the token
# and origin rules, what the page is fed; its page is web/page/ (installed to share/lauv-hil/web).
add_library(lauv_bridge_web STATIC
  web/web_access.cpp
  web/web_static_files.cpp
  web/web_http_session.cpp
  web/web_socket_session.cpp
  web/web_server.cpp
  web/vehicle_feed.cpp
)
target_include_directories(lauv_bridge_web PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(lauv_bridge_web PUBLIC lauv_bridge_control lauv_bridge_text lauv_firmware_shim Boost::headers
  nlohmann_json::nlohmann_json fmt::fmt)

# Campaigns (`lauv-hil campaign`): missions x faults x seeds, each job judged by its verdicts,
# run here or on Slurm, one report.
add_library(lauv_bridge_campaign STATIC
  campaign/verdict.cpp
  campaign/campaign_report.cpp
  campaign/campaign_report_html.cpp
  campaign/campaign_file.cpp
  campaign/campaign_plan.cpp
  campaign/child_process.cpp
  campaign/campaign_job.cpp
  campaign/local_executor.cpp
  campaign/slurm_executor.cpp
)
target_include_directories(lauv_bridge_campaign PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(lauv_bridge_campaign PUBLIC lauv_bridge_config lauv_data_paths lauv_yaml_guard lauv_bridge_control
  lauv_bridge_runtime yaml-cpp fmt::fmt nlohmann_json::nlohmann_json)

add_library(lauv_bridge_commands STATIC
  commands/cli_checks.cpp
  commands/trim_command.cpp
  commands/sim_command.cpp
  commands/config_command.cpp
  commands/run_command.cpp
  commands/daemon_options.cpp
  commands/ctl_command.cpp
  commands/jitter_command.cpp
  commands/bus_analysis_command.cpp
  commands/replay_command.cpp
  commands/startup_signals.cpp
  commands/campaign_command.cpp
)
target_include_directories(lauv_bridge_commands PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(lauv_bridge_commands PUBLIC lauv_bridge_control)
target_link_libraries(lauv_bridge_commands PUBLIC lauv_bridge_config lauv_bridge_runtime lauv_bridge_analysis lauv_bridge_campaign CLI11::CLI11 nlohmann_json::nlohmann_json)

add_executable(lauv-hil main.cpp)
target_link_libraries(lauv-hil PRIVATE lauv_bridge_commands lauv_version)
# The runner answers the control socket and serves the live view.
target_link_libraries(lauv_bridge_runtime PUBLIC lauv_bridge_control lauv_bridge_web)
