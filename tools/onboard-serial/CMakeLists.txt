# tools/onboard-serial: a stand-in for the LAUV's on-board software on the vehicle's serial
# lines. It knows only the devices' wire protocols (written from /work/shared/protocols) and
# the demo's control law, so it drives `lauv-hil run --set devices_on=serial` (or real
# devices) exactly as an on-board computer would: no firmware-shim, sim-core or bridge code.
# The driver-side protocol clients are a library: the virtual-time tests of the LAUV's own
# roll loop (tests/onboard) speak SCRTv4 through the same code.
add_library(lauv_onboard_serial_clients STATIC
  serial_port.cpp
  lucl.cpp
  broom_client.cpp
  scrtv4_client.cpp
  keller_client.cpp
  gx3_client.cpp
  umodem_client.cpp
  run_log.cpp
)
target_include_directories(lauv_onboard_serial_clients PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(lauv_onboard_serial_clients PUBLIC fmt::fmt nlohmann_json::nlohmann_json)

add_executable(lauv-onboard-serial main.cpp)
target_link_libraries(lauv-onboard-serial PRIVATE lauv_onboard_serial_clients lauv_onboard_controller lauv_version CLI11::CLI11)
