include(GoogleTest)

add_library(lauv_test_support STATIC support/run_command.cpp support/child_process.cpp support/test_can_socket.cpp support/driver_protocols.cpp
  support/pty_driver.cpp support/truth_log.cpp support/bridge_facts.cpp support/serial_traffic_log.cpp
  support/test_files.cpp support/loopback_tcp.cpp support/bridge_run.cpp support/run_logs.cpp support/candump_log.cpp)
target_include_directories(lauv_test_support PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/support)
target_compile_definitions(lauv_test_support PUBLIC
  LAUV_SOURCE_DIR="${PROJECT_SOURCE_DIR}" LAUV_BINARY_DIR="${PROJECT_BINARY_DIR}")
target_link_libraries(lauv_test_support PUBLIC GTest::gtest GTest::gtest_main lauv_bridge_config lauv_can_defs fmt::fmt
  nlohmann_json::nlohmann_json)

function(lauv_test name)
  add_executable(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE lauv_test_support)
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 300)
endfunction()

# A long real-time test on the host: holds the same lock as the UML real-time tests so the
# two cores are never shared by two of them.
function(lauv_realtime_test name)
  add_executable(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE lauv_test_support)
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 300 RESOURCE_LOCK realtime_uml)
endfunction()

lauv_test(sim_core_tests
  sim-core/kinematics_test.cpp
  sim-core/hydrodynamics_test.cpp
  sim-core/restoring_test.cpp
  sim-core/actuation_test.cpp
  sim-core/fin_lift_test.cpp
  sim-core/actuator_dynamics_test.cpp
  sim-core/vehicle_simulation_test.cpp
  sim-core/world_simulation_test.cpp
  sim-core/sensor_models_test.cpp
  sim-core/trim_test.cpp
)
lauv_test(bridge_config_tests bridge/simulation_config_test.cpp bridge/geomagnetic_field_test.cpp bridge/latency_histogram_test.cpp
  bridge/serial_link_test.cpp bridge/tcp_serial_link_test.cpp bridge/serial_bounds_test.cpp bridge/event_rate_limiter_test.cpp bridge/log_text_test.cpp
  bridge/can_interface_info_test.cpp bridge/world_config_test.cpp bridge/can_controller_state_test.cpp)
target_link_libraries(bridge_config_tests PRIVATE lauv_bridge_runtime)
# The restbus replay's schedule (times, node filter, loop, malformed input).
lauv_test(replay_schedule_tests bridge/replay_schedule_test.cpp)
# The CAN bus's timing model (arbitration, queues, frame times), in virtual time.
lauv_test(can_bus_tests bus/can_bus_model_test.cpp bus/can_response_time_test.cpp bus/can_bus_errors_test.cpp)
target_link_libraries(can_bus_tests PRIVATE lauv_can_bus lauv_bridge_analysis)
target_link_libraries(replay_schedule_tests PRIVATE lauv_bridge_runtime lauv_bridge_analysis)
# The device registry: one entry per twin, ids, short names, seeds, config paths.
lauv_test(device_registry_tests bridge/device_registry_test.cpp)
target_link_libraries(device_registry_tests PRIVATE lauv_bridge_runtime)
# The run logs' writer thread, its byte cap and can.log's time order.
lauv_test(log_writer_tests bridge/log_file_test.cpp bridge/stamp_order_window_test.cpp bridge/pcapng_writer_test.cpp)
target_link_libraries(log_writer_tests PRIVATE lauv_bridge_runtime lauv_bridge_analysis lauv_version)
lauv_test(cli_tests cli/trim_tables_test.cpp cli/sim_command_test.cpp cli/config_files_test.cpp cli/command_line_inputs_test.cpp
  cli/daemon_inputs_test.cpp cli/speedup_test.cpp cli/world_run_test.cpp cli/replay_inputs_test.cpp cli/run_folder_test.cpp cli/user_inputs_test.cpp
  cli/bus_analysis_test.cpp)
# The status line on a pseudo-terminal (forkpty: libutil).
lauv_test(cli_terminal_tests cli/status_line_test.cpp)
target_link_libraries(cli_terminal_tests PRIVATE util lauv_bridge_runtime)
add_dependencies(cli_tests lauv-hil lauv-onboard-serial)

# Device names in fault targets and ctl with devices_on: both, through `lauv-hil run`/`ctl` on
# vcan0 (inside User-Mode Linux where the kernel has no CAN).
add_executable(cli_device_target_tests cli/device_targets_test.cpp)
target_link_libraries(cli_device_target_tests PRIVATE lauv_test_support)
add_dependencies(cli_device_target_tests lauv-hil)
add_test(NAME cli_device_targets COMMAND ${PROJECT_SOURCE_DIR}/tools/with-vcan -i vcan0 -- $<TARGET_FILE:cli_device_target_tests>)
set_tests_properties(cli_device_targets PROPERTIES TIMEOUT 400 RESOURCE_LOCK realtime_uml)

# The live control socket: protocol, server on real sockets, `lauv-hil ctl` against it.
lauv_test(control_tests
  control/control_test_support.cpp
  control/line_framer_test.cpp
  control/control_protocol_test.cpp
  control/control_server_test.cpp
  control/ctl_request_test.cpp
  control/ctl_command_test.cpp
)
target_link_libraries(control_tests PRIVATE lauv_bridge_control)
add_dependencies(control_tests lauv-hil)

# The live view (run --web): its access rules, what it is fed, its server on real sockets.
lauv_test(web_tests
  web/web_access_test.cpp
  web/vehicle_feed_test.cpp
  web/web_server_test.cpp
  control/control_test_support.cpp
)
target_include_directories(web_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(web_tests PRIVATE lauv_bridge_web)

# Campaigns: the verdicts on a job's logs, the report.
lauv_test(campaign_tests
  campaign/criteria_parse_test.cpp
  campaign/verdict_signal_test.cpp
  campaign/verdict_job_test.cpp
  campaign/campaign_report_test.cpp
)
target_link_libraries(campaign_tests PRIVATE lauv_bridge_campaign)
# `lauv-hil campaign` as a user runs it (fast jobs, and real-time ones with lauv-onboard-serial).
lauv_realtime_test(campaign_cli_tests campaign/campaign_cli_test.cpp)
add_dependencies(campaign_cli_tests lauv-hil lauv-onboard-serial)
# `campaign submit` on a real single-node Slurm started by the test (tools/slurm-local), its
# verdicts equal to the local executor's; skipped (77) without slurm-wlm and munge.
add_test(NAME campaign_slurm COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/campaign/slurm_campaign_test.sh ${PROJECT_BINARY_DIR} ${PROJECT_SOURCE_DIR})
set_tests_properties(campaign_slurm PROPERTIES TIMEOUT 400 SKIP_RETURN_CODE 77)

# The Python control client (tools/python/lauv_hil_ctl.py, installed with the package): its pytest
# example of a HIL test against a real `lauv-hil run` on ptys.
# Debian's python3 (where python3-pytest and the installed client live), not another one on PATH.
find_program(LAUV_SYSTEM_PYTHON3 python3 PATHS /usr/bin NO_DEFAULT_PATH)
if(NOT LAUV_SYSTEM_PYTHON3)
  set(LAUV_SYSTEM_PYTHON3 python3)
endif()
# The live view in a real headless browser (chromium + python3-selenium) against a real-time run
# flown by lauv-onboard-serial; real time: never beside another real-time test.
add_test(NAME web_live_view_browser
  COMMAND ${LAUV_SYSTEM_PYTHON3} -m pytest -q -s -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}/web/test_live_view_browser.py)
set_tests_properties(web_live_view_browser PROPERTIES TIMEOUT 400 RESOURCE_LOCK realtime_uml
  ENVIRONMENT "PYTHONPATH=${PROJECT_SOURCE_DIR}/tools/python:${CMAKE_CURRENT_SOURCE_DIR}/support;LAUV_HIL=$<TARGET_FILE:lauv-hil>;LAUV_ONBOARD_SERIAL=$<TARGET_FILE:lauv-onboard-serial>;PYTHONDONTWRITEBYTECODE=1")
# A campaign's report.html in headless Chromium: it loads, every plot draws, the numbers are report.json's.
add_test(NAME campaign_report_browser
  COMMAND ${LAUV_SYSTEM_PYTHON3} -m pytest -q -s -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}/campaign/test_campaign_report_browser.py)
set_tests_properties(campaign_report_browser PROPERTIES TIMEOUT 300
  ENVIRONMENT "PYTHONPATH=${CMAKE_CURRENT_SOURCE_DIR}/support;LAUV_CAMPAIGN_REPORT=$<TARGET_FILE:lauv-hil> campaign report;PYTHONDONTWRITEBYTECODE=1")
add_test(NAME python_ctl_client COMMAND ${LAUV_SYSTEM_PYTHON3} -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}/python)
set_tests_properties(python_ctl_client PROPERTIES TIMEOUT 300
  ENVIRONMENT "PYTHONPATH=${PROJECT_SOURCE_DIR}/tools/python;LAUV_HIL=$<TARGET_FILE:lauv-hil>;PYTHONDONTWRITEBYTECODE=1")

add_subdirectory(can-defs)
add_subdirectory(package)
add_subdirectory(vcan)
add_subdirectory(onboard)
add_subdirectory(serial)

lauv_test(firmware_shim_tests firmware-shim/can_twins_test.cpp)
target_link_libraries(firmware_shim_tests PRIVATE lauv_firmware_shim)
target_include_directories(firmware_shim_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/firmware-shim)

# End-to-end on a real SocketCAN bus: the gtest binary runs inside tools/with-vcan (User-
# Mode Linux where the kernel has no CAN). One UML boot per test binary; real-time tests
# hold a lock so they never share the two cores with each other.
add_executable(e2e_bus_tests e2e/bus_e2e_test.cpp)
target_link_libraries(e2e_bus_tests PRIVATE lauv_test_support)
add_dependencies(e2e_bus_tests lauv-hil)
add_test(NAME e2e_bus COMMAND ${PROJECT_SOURCE_DIR}/tools/with-vcan -i vcan0 -- $<TARGET_FILE:e2e_bus_tests>)
set_tests_properties(e2e_bus PROPERTIES TIMEOUT 300 RESOURCE_LOCK realtime_uml)

add_executable(e2e_mission_tests e2e/mission_e2e_test.cpp)
target_link_libraries(e2e_mission_tests PRIVATE lauv_test_support)
add_dependencies(e2e_mission_tests lauv-hil lauv-onboard-demo)
add_test(NAME e2e_mission COMMAND ${PROJECT_SOURCE_DIR}/tools/with-vcan -i vcan0 -- $<TARGET_FILE:e2e_mission_tests>)
set_tests_properties(e2e_mission PROPERTIES TIMEOUT 400 RESOURCE_LOCK realtime_uml)
# A bit-error storm on DEPTH during the demo's mission: the demo stops on its lost depth data.
add_executable(e2e_bus_error_mission_tests e2e/bus_error_mission_e2e_test.cpp)
target_link_libraries(e2e_bus_error_mission_tests PRIVATE lauv_test_support)
add_dependencies(e2e_bus_error_mission_tests lauv-hil lauv-onboard-demo)
add_test(NAME e2e_bus_error_mission COMMAND ${PROJECT_SOURCE_DIR}/tools/with-vcan -i vcan0 -- $<TARGET_FILE:e2e_bus_error_mission_tests>)
set_tests_properties(e2e_bus_error_mission PROPERTIES TIMEOUT 300 RESOURCE_LOCK realtime_uml)

# Restbus replay: a demo mission recorded, then flown again with its MCU frames replayed.
add_executable(e2e_replay_tests e2e/replay_e2e_test.cpp)
target_link_libraries(e2e_replay_tests PRIVATE lauv_test_support)
add_dependencies(e2e_replay_tests lauv-hil lauv-onboard-demo)
add_test(NAME e2e_replay COMMAND ${PROJECT_SOURCE_DIR}/tools/with-vcan -i vcan0 -- $<TARGET_FILE:e2e_replay_tests>)
set_tests_properties(e2e_replay PROPERTIES TIMEOUT 600 RESOURCE_LOCK realtime_uml)

# A world of vehicles on two buses (vcan0, vcan1) and serial ptys, each flown by its own on-board process.
add_executable(e2e_world_tests e2e/world_e2e_test.cpp)
target_link_libraries(e2e_world_tests PRIVATE lauv_test_support)
add_dependencies(e2e_world_tests lauv-hil lauv-onboard-demo)
add_test(NAME e2e_world COMMAND ${PROJECT_SOURCE_DIR}/tools/with-vcan -i vcan0 -i vcan1 -- $<TARGET_FILE:e2e_world_tests>)
set_tests_properties(e2e_world PROPERTIES TIMEOUT 600 RESOURCE_LOCK realtime_uml)

lauv_test(e2e_serial_tests e2e/serial_e2e_test.cpp)
add_dependencies(e2e_serial_tests lauv-hil)

# The serial closed loop in real time (~75 s): lauv-hil's serial twins on ptys flown by
# lauv-onboard-serial; judged on truth.csv.
lauv_realtime_test(e2e_serial_closed_loop_tests e2e/serial_closed_loop_test.cpp)
add_dependencies(e2e_serial_closed_loop_tests lauv-hil lauv-onboard-serial)

# lauv-hil jitter: capture reader, statistics, bus load, pairs, timing files and the CLI.
lauv_test(analysis_tests
  analysis/capture_test.cpp
  analysis/pcap_capture_test.cpp
  analysis/period_statistics_test.cpp
  analysis/bus_load_test.cpp
  analysis/pair_latency_test.cpp
  analysis/timing_report_test.cpp
  analysis/jitter_cli_test.cpp
)
target_link_libraries(analysis_tests PRIVATE lauv_bridge_analysis lauv_bridge_runtime)
add_dependencies(analysis_tests lauv-hil)

# A real capture: lauv-hil run on vcan0 (UML where needed), then lauv-hil jitter on its can.log.
add_executable(e2e_jitter_tests e2e/jitter_e2e_test.cpp)
target_link_libraries(e2e_jitter_tests PRIVATE lauv_test_support)
add_dependencies(e2e_jitter_tests lauv-hil)
add_test(NAME e2e_jitter COMMAND ${PROJECT_SOURCE_DIR}/tools/with-vcan -i vcan0 -- $<TARGET_FILE:e2e_jitter_tests>)
set_tests_properties(e2e_jitter PROPERTIES TIMEOUT 300 RESOURCE_LOCK realtime_uml)
# A real run's can.log (time order, T/R flags) read back by log2asc, python-can and lauv-hil jitter.
add_test(NAME e2e_can_log_readers COMMAND ${PROJECT_SOURCE_DIR}/tools/with-vcan -i vcan0 --
  ${CMAKE_CURRENT_SOURCE_DIR}/e2e/can_log_readers.sh $<TARGET_FILE:lauv-hil> ${PROJECT_SOURCE_DIR}/config/lauv.yaml
  ${PROJECT_SOURCE_DIR}/can-defs/lauv.dbc)
set_tests_properties(e2e_can_log_readers PROPERTIES TIMEOUT 300 RESOURCE_LOCK realtime_uml)
# Run --pcap read by tshark (the frames of can.log, both clocks) and by lauv-hil jitter.
add_test(NAME e2e_pcap_readers COMMAND ${PROJECT_SOURCE_DIR}/tools/with-vcan -i vcan0 --
  ${CMAKE_CURRENT_SOURCE_DIR}/e2e/pcap_readers.sh $<TARGET_FILE:lauv-hil> ${PROJECT_SOURCE_DIR}/config/lauv.yaml
  ${PROJECT_SOURCE_DIR}/can-defs/lauv.dbc)
set_tests_properties(e2e_pcap_readers PROPERTIES TIMEOUT 300 RESOURCE_LOCK realtime_uml)
# ENOBUFS on CAN sends (made by an LD_PRELOAD of sendmmsg: vcan never refuses): the
# retry queue sends every frame in order, and beyond its bound drops and reports.
add_library(lauv_sendmmsg_enobufs MODULE support/sendmmsg_enobufs_preload.cpp)
target_link_libraries(lauv_sendmmsg_enobufs PRIVATE ${CMAKE_DL_LIBS})
add_test(NAME e2e_can_enobufs COMMAND ${PROJECT_SOURCE_DIR}/tools/with-vcan -i vcan0 --
  ${CMAKE_CURRENT_SOURCE_DIR}/e2e/can_enobufs.sh $<TARGET_FILE:lauv-hil> ${PROJECT_SOURCE_DIR}/config/lauv.yaml
  $<TARGET_FILE:lauv_sendmmsg_enobufs>)
set_tests_properties(e2e_can_enobufs PROPERTIES TIMEOUT 300 RESOURCE_LOCK realtime_uml)
add_dependencies(lauv_sendmmsg_enobufs lauv-hil)
# Replay under ENOBUFS: a recorded frame counts as replayed only once it is on the bus.
add_test(NAME e2e_replay_enobufs COMMAND ${PROJECT_SOURCE_DIR}/tools/with-vcan -i vcan0 --
  ${CMAKE_CURRENT_SOURCE_DIR}/e2e/replay_enobufs.sh $<TARGET_FILE:lauv-hil> ${PROJECT_SOURCE_DIR}/config/lauv.yaml
  $<TARGET_FILE:lauv_sendmmsg_enobufs>)
set_tests_properties(e2e_replay_enobufs PROPERTIES TIMEOUT 300 RESOURCE_LOCK realtime_uml)
# Replay --speedup 4 --rt: the recorded frames in a quarter of the wall time.
add_test(NAME e2e_replay_pacing COMMAND ${PROJECT_SOURCE_DIR}/tools/with-vcan -i vcan0 --
  ${CMAKE_CURRENT_SOURCE_DIR}/e2e/replay_pacing.sh $<TARGET_FILE:lauv-hil> ${PROJECT_SOURCE_DIR}/config/lauv.yaml)
set_tests_properties(e2e_replay_pacing PROPERTIES TIMEOUT 300 RESOURCE_LOCK realtime_uml)
# The CAN controller's state from error frames put on vcan0 (events, status, summary).
add_test(NAME e2e_can_controller_state COMMAND ${PROJECT_SOURCE_DIR}/tools/with-vcan -i vcan0 --
  ${CMAKE_CURRENT_SOURCE_DIR}/e2e/can_controller_state.sh $<TARGET_FILE:lauv-hil> ${PROJECT_SOURCE_DIR}/config/lauv.yaml)
set_tests_properties(e2e_can_controller_state PROPERTIES TIMEOUT 300 RESOURCE_LOCK realtime_uml)
add_test(NAME e2e_can_tx_stamps COMMAND ${PROJECT_SOURCE_DIR}/tools/with-vcan -i vcan0 --
  ${CMAKE_CURRENT_SOURCE_DIR}/e2e/can_tx_stamps.sh $<TARGET_FILE:lauv-hil> ${PROJECT_SOURCE_DIR}/config/lauv.yaml)
set_tests_properties(e2e_can_tx_stamps PROPERTIES TIMEOUT 300 RESOURCE_LOCK realtime_uml)
# Classic bus timing on vcan0 (the default there): no frames overlapping in can.log, priority
# order, every periodic ID within bus-analysis's bound, the choice in the summary.
add_test(NAME e2e_can_bus_timing COMMAND ${PROJECT_SOURCE_DIR}/tools/with-vcan -i vcan0 --
  ${CMAKE_CURRENT_SOURCE_DIR}/e2e/can_bus_timing.sh $<TARGET_FILE:lauv-hil> ${PROJECT_SOURCE_DIR}/config/lauv.yaml
  $<TARGET_FILE:frame_bits_sum>)
set_tests_properties(e2e_can_bus_timing PROPERTIES TIMEOUT 300)
add_test(NAME e2e_can_bus_errors COMMAND ${PROJECT_SOURCE_DIR}/tools/with-vcan -i vcan0 --
  ${CMAKE_CURRENT_SOURCE_DIR}/e2e/can_bus_errors.sh $<TARGET_FILE:lauv-hil> ${PROJECT_SOURCE_DIR}/config/lauv.yaml)
set_tests_properties(e2e_can_bus_errors PROPERTIES TIMEOUT 300)
add_test(NAME e2e_can_bus_flood_load COMMAND ${PROJECT_SOURCE_DIR}/tools/with-vcan -i vcan0 --
  ${CMAKE_CURRENT_SOURCE_DIR}/e2e/can_bus_flood_load.sh $<TARGET_FILE:lauv-hil> ${PROJECT_SOURCE_DIR}/config/lauv.yaml
  $<TARGET_FILE:frame_bits_sum>)
set_tests_properties(e2e_can_bus_flood_load PROPERTIES TIMEOUT 300)
add_test(NAME e2e_can_bus_load_canbusload COMMAND ${PROJECT_SOURCE_DIR}/tools/with-vcan -i vcan0 --
  ${CMAKE_CURRENT_SOURCE_DIR}/e2e/can_bus_load_canbusload.sh $<TARGET_FILE:lauv-hil> ${PROJECT_SOURCE_DIR}/config/lauv.yaml
  $<TARGET_FILE:frame_bits_sum>)
set_tests_properties(e2e_can_bus_load_canbusload PROPERTIES TIMEOUT 300 RESOURCE_LOCK realtime_uml)
add_test(NAME e2e_can_error_storm COMMAND ${PROJECT_SOURCE_DIR}/tools/with-vcan -i vcan0 --
  ${CMAKE_CURRENT_SOURCE_DIR}/e2e/can_error_storm.sh $<TARGET_FILE:lauv-hil> ${PROJECT_SOURCE_DIR}/config/lauv.yaml)
set_tests_properties(e2e_can_error_storm PROPERTIES TIMEOUT 300 RESOURCE_LOCK realtime_uml)

# Each serial twin through its pty, this process playing the on-board driver from the spec
# (one lauv-hil per test, only that device enabled; gtest_discover_tests runs them in parallel).
lauv_test(e2e_serial_devices_tests
  e2e/serial_driver_checks.cpp
  e2e/lucl_replies.cpp
  e2e/nmea_replies.cpp
  e2e/serial_devices_broom_e2e_test.cpp
  e2e/serial_devices_scrtv4_e2e_test.cpp
  e2e/serial_devices_keller_e2e_test.cpp
  e2e/serial_devices_gx3_e2e_test.cpp
  e2e/serial_devices_umodem_e2e_test.cpp
  e2e/serial_devices_gps_e2e_test.cpp)
add_dependencies(e2e_serial_devices_tests lauv-hil)

# Fault injection: the scenario loader and the engine in virtual time.
lauv_test(fault_tests faults/scenario_loader_test.cpp faults/fault_engine_test.cpp faults/value_rules_test.cpp)
target_link_libraries(fault_tests PRIVATE lauv_bridge_runtime)

# Fault injection end to end on vcan (inside User-Mode Linux where the kernel has no CAN).
add_executable(e2e_fault_tests e2e/fault_e2e_test.cpp)
target_link_libraries(e2e_fault_tests PRIVATE lauv_test_support)
add_dependencies(e2e_fault_tests lauv-hil lauv-onboard-demo)
add_test(NAME e2e_faults COMMAND ${PROJECT_SOURCE_DIR}/tools/with-vcan -i vcan0 -- $<TARGET_FILE:e2e_fault_tests>)
set_tests_properties(e2e_faults PROPERTIES TIMEOUT 400 RESOURCE_LOCK realtime_uml)

# Fault injection on the serial links, end to end: lauv-hil's twins on ptys, this process the
# drivers; link and device faults per window, the control socket live, fast-mode determinism.
lauv_test(e2e_serial_fault_tests
  e2e/serial_driver_checks.cpp
  e2e/keller_driver_view.cpp
  e2e/serial_fault_keller_e2e_test.cpp
  e2e/serial_fault_gx3_e2e_test.cpp
  e2e/serial_fault_control_e2e_test.cpp
  e2e/serial_fault_determinism_e2e_test.cpp)
add_dependencies(e2e_serial_fault_tests lauv-hil)

# Bytes from outside and full disks through the user's path: non-UTF-8 on the serial lines
# and in scenario names, logs on /dev/full and a tiny tmpfs, log modes, control addresses.
lauv_test(e2e_inputs_tests e2e/inputs_e2e_test.cpp)
add_dependencies(e2e_inputs_tests lauv-hil)

# The bridge measures itself: tests/timing/.
add_subdirectory(timing)

# Floods and clients that stop reading on the serial lines, end to end in real time.
lauv_realtime_test(e2e_serial_flood_tests e2e/serial_flood_e2e_test.cpp)
add_dependencies(e2e_serial_flood_tests lauv-hil)

# A flood on a command ID on vcan0 (inside User-Mode Linux where the kernel has no CAN).
add_executable(e2e_can_flood_tests e2e/can_flood_e2e_test.cpp)
target_link_libraries(e2e_can_flood_tests PRIVATE lauv_test_support)
add_dependencies(e2e_can_flood_tests lauv-hil)
add_test(NAME e2e_can_flood COMMAND ${PROJECT_SOURCE_DIR}/tools/with-vcan -i vcan0 -- $<TARGET_FILE:e2e_can_flood_tests>)
set_tests_properties(e2e_can_flood PROPERTIES TIMEOUT 300 RESOURCE_LOCK realtime_uml)

# Input on arrival: a poll's reply at arrival + latency, a command acting from
# its arrival time; the daemon in real time on ptys, this process as the driver.
# Peers outside the daemon (TCP clients of a serial line, a --pcap FIFO's reader) end only
# themselves: the TCP cases on the host, the FIFO's (CAN frames) on vcan0.
add_executable(e2e_outside_peers_tests e2e/outside_peers_e2e_test.cpp)
target_link_libraries(e2e_outside_peers_tests PRIVATE lauv_test_support)
add_dependencies(e2e_outside_peers_tests lauv-hil)
add_test(NAME e2e_outside_peers_tcp COMMAND e2e_outside_peers_tests --gtest_filter=-*Fifo*)
add_test(NAME e2e_outside_peers_fifo
  COMMAND ${PROJECT_SOURCE_DIR}/tools/with-vcan -i vcan0 -- $<TARGET_FILE:e2e_outside_peers_tests> --gtest_filter=*Fifo*)
set_tests_properties(e2e_outside_peers_tcp e2e_outside_peers_fifo PROPERTIES TIMEOUT 300)

lauv_test(e2e_arrival_timing_tests e2e/arrival_timing_e2e_test.cpp)
add_dependencies(e2e_arrival_timing_tests lauv-hil)
