# tests/can-defs: the DBC parser, the codec, E2E protection, the candump format, lauv-candump-decode
# and a frame's bits on the wire.
lauv_test(can_defs_tests
  lauv_dbc_test.cpp
  dbc_parser_test.cpp
  dbc_errors_test.cpp
  codec_test.cpp
  e2e_test.cpp
  candump_test.cpp
  candump_decode_test.cpp
  frame_bits_test.cpp
)
target_link_libraries(can_defs_tests PRIVATE lauv_can_defs lauv_version GTest::gmock)
add_dependencies(can_defs_tests lauv-candump-decode)

# The DBC read by canmatrix (Debian python3-canmatrix, the Debian interpreter) against the
# project's own parse: every message and signal. Skipped (77) when canmatrix is missing.
add_executable(lauv_dbc_dump dbc_dump_main.cpp)
target_link_libraries(lauv_dbc_dump PRIVATE lauv_can_defs nlohmann_json::nlohmann_json)
find_program(LAUV_DEBIAN_PYTHON python3 PATHS /usr/bin NO_DEFAULT_PATH)
add_test(NAME dbc_canmatrix_agrees
  COMMAND ${LAUV_DEBIAN_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/canmatrix_compare.py $<TARGET_FILE:lauv_dbc_dump>
    ${PROJECT_SOURCE_DIR}/can-defs/lauv.dbc)
set_tests_properties(dbc_canmatrix_agrees PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 60)

# Exact bits on the wire against can-utils' canbusload -e, on vcan0 inside tools/with-vcan.
add_executable(frame_bits_sum frame_bits_sum_main.cpp)
target_link_libraries(frame_bits_sum PRIVATE lauv_can_defs)
add_test(NAME can_frame_bits_canbusload
  COMMAND ${PROJECT_SOURCE_DIR}/tools/with-vcan -i vcan0 -- ${CMAKE_CURRENT_SOURCE_DIR}/canbusload_agrees.sh $<TARGET_FILE:frame_bits_sum>)
set_tests_properties(can_frame_bits_canbusload PROPERTIES TIMEOUT 300)
