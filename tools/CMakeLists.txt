# tools/: command-line tools around the daemon; the shell tools (demo, test, build,
# install-deps, plot-dive, with-vcan) live beside this file.
if(LAUV_BUILD_BENCHMARKS)
  find_package(benchmark REQUIRED)
  add_executable(lauv-bench-physics bench/physics_bench.cpp)
  target_compile_definitions(lauv-bench-physics PRIVATE LAUV_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  target_link_libraries(lauv-bench-physics PRIVATE lauv_bridge_config benchmark::benchmark)
  add_executable(lauv-bench-jitter bench/jitter_bench.cpp)
  target_compile_definitions(lauv-bench-jitter PRIVATE LAUV_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  target_link_libraries(lauv-bench-jitter PRIVATE lauv_bridge_analysis benchmark::benchmark)
  # The cost of the bridge measuring itself (with and without, per step).
  add_executable(lauv-bench-step-timing bench/step_timing_bench.cpp)
  target_compile_definitions(lauv-bench-step-timing PRIVATE LAUV_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  target_link_libraries(lauv-bench-step-timing PRIVATE lauv_bridge_runtime benchmark::benchmark)
  # N vehicles in one ODE world, one step.
  add_executable(lauv-bench-world bench/world_bench.cpp)
  target_compile_definitions(lauv-bench-world PRIVATE LAUV_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  target_link_libraries(lauv-bench-world PRIVATE lauv_bridge_config benchmark::benchmark)
  # The UART byte pacer with a large queue, against a deque-of-bytes pacer.
  add_executable(lauv-bench-byte-pacer bench/byte_pacer_bench.cpp)
  target_link_libraries(lauv-bench-byte-pacer PRIVATE lauv_bridge_runtime benchmark::benchmark)
  # The loop thread's cost per CAN frame logged into can.log.
  add_executable(lauv-bench-can-log bench/can_log_bench.cpp)
  target_link_libraries(lauv-bench-can-log PRIVATE lauv_bridge_runtime benchmark::benchmark)
  # The CAN bus model's cost per frame (classic bus timing), and a frame's exact bits.
  add_executable(lauv-bench-can-bus bench/can_bus_bench.cpp)
  target_link_libraries(lauv-bench-can-bus PRIVATE lauv_can_bus benchmark::benchmark)
  # The campaign report (report.json, .csv, .html) of 1000 judged jobs.
  add_executable(lauv-bench-campaign-report bench/campaign_report_bench.cpp)
  target_link_libraries(lauv-bench-campaign-report PRIVATE lauv_bridge_campaign benchmark::benchmark)
endif()

if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/candump-decode/CMakeLists.txt)
  add_subdirectory(candump-decode)
endif()
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/onboard-demo/CMakeLists.txt)
  add_subdirectory(onboard-demo)
endif()
# The serial stand-in shares the demo's control law (lauv_onboard_controller).
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/onboard-serial/CMakeLists.txt AND TARGET lauv_onboard_controller)
  add_subdirectory(onboard-serial)
endif()
# The driver-side probe of tools/rt-report (needs the serial clients and the config loader).
if(TARGET lauv_onboard_serial_clients)
  add_subdirectory(rt-probe)
endif()
