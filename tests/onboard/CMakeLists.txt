# tests/onboard: the on-board demo's controller, alone and closed-loop on the vehicle model;
# and a stand-in of the LAUV's own (DUNE's) roll loop flying the model through the SCRTv4 twin.
lauv_test(onboard_tests
  controller_test.cpp
  closed_loop_test.cpp
  world_closed_loop_test.cpp
)
target_link_libraries(onboard_tests PRIVATE lauv_onboard_controller)

lauv_test(dune_roll_loop_tests
  dune_autopilot_standin.cpp
  dune_roll_loop_test.cpp
)
target_link_libraries(dune_roll_loop_tests PRIVATE lauv_firmware_shim lauv_onboard_serial_clients)
