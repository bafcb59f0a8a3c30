# The LUCL-framed actuator controller twins: BROOM (thruster) and SCRTv4 (fins).
lauv_test(lucl_twins_tests
  ${CMAKE_CURRENT_LIST_DIR}/lucl_framing_test.cpp
  ${CMAKE_CURRENT_LIST_DIR}/lucl_broom_test.cpp
  ${CMAKE_CURRENT_LIST_DIR}/lucl_scrtv4_test.cpp
)
target_link_libraries(lucl_twins_tests PRIVATE lauv_firmware_shim)
target_include_directories(lucl_twins_tests PRIVATE ${CMAKE_CURRENT_LIST_DIR})
