# tools/rt-probe: the measuring side of tools/rt-report. It plays an on-board driver with
# precise CLOCK_MONOTONIC stamps (a 50 Hz 3DM-GX3 poller at random phases; a CAN command
# sender) and writes what it saw as JSON; the script puts it beside cyclictest and the
# daemon's own timing.json.
add_executable(lauv-rt-probe main.cpp sample_stats.cpp serial_poller.cpp can_commander.cpp)
target_link_libraries(lauv-rt-probe PRIVATE lauv_onboard_serial_clients lauv_bridge_config lauv_bridge_analysis
  lauv_can_defs CLI11::CLI11 fmt::fmt nlohmann_json::nlohmann_json)
