# tools/onboard-serial: a stand-in for the LAUV's on-board software on the vehicle's serial
# lines. It knows only the devices' wire protocols (written from /work/shared/protocols) and
# the demo's control law, so it drives `lauv-hil run --set devices_on=serial` (or real
# devices) exactly as an on-board computer would: no firmware-shim, sim-core or bridge code.
add_executable(lauv-onboard-serial
  main.cpp
  serial_port.cpp
  lucl.cpp
  broom_client.cpp
  scrtv4_client.cpp
  keller_client.cpp
  gx3_client.cpp
  umodem_client.cpp
  run_log.cpp
)
target_link_libraries(lauv-onboard-serial PRIVATE lauv_onboard_controller CLI11::CLI11 fmt::fmt
  nlohmann_json::nlohmann_json)
