# The NMEA-0183-style twins: the shared sentence layer, the WHOI Micro-Modem (LBL) and the
# u-blox GPS. The capture tests read tests/serial/data/{umodem,gps}.txt (copies of the protocol specs' captures).
lauv_test(nmea_twins_tests
  ${CMAKE_CURRENT_LIST_DIR}/nmea_sentence_test.cpp
  ${CMAKE_CURRENT_LIST_DIR}/umodem_vectors_test.cpp
  ${CMAKE_CURRENT_LIST_DIR}/umodem_capture_test.cpp
  ${CMAKE_CURRENT_LIST_DIR}/umodem_lbl_test.cpp
  ${CMAKE_CURRENT_LIST_DIR}/umodem_peer_ping_test.cpp
  ${CMAKE_CURRENT_LIST_DIR}/gps_vectors_test.cpp
  ${CMAKE_CURRENT_LIST_DIR}/gps_twin_test.cpp
)
target_link_libraries(nmea_twins_tests PRIVATE lauv_firmware_shim)
target_include_directories(nmea_twins_tests PRIVATE ${CMAKE_CURRENT_LIST_DIR})
