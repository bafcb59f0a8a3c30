# tests/can-defs: the DBC parser, the codec, E2E protection and lauv-candump-decode.
lauv_test(can_defs_tests
  lauv_dbc_test.cpp
  dbc_parser_test.cpp
  dbc_errors_test.cpp
  codec_test.cpp
  e2e_test.cpp
  candump_line_test.cpp
  candump_decode_test.cpp
)
target_link_libraries(can_defs_tests PRIVATE lauv_can_defs lauv_candump_decode GTest::gmock)
add_dependencies(can_defs_tests lauv-candump-decode)
