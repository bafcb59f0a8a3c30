# tests/onboard: the on-board demo's controller, alone and closed-loop on the vehicle model.
lauv_test(onboard_tests
  controller_test.cpp
  closed_loop_test.cpp
)
target_link_libraries(onboard_tests PRIVATE lauv_onboard_controller)
