# tests/can-defs: the DBC parser, the codec, E2E protection, the candump format and lauv-candump-decode.
lauv_test(can_defs_tests
  lauv_dbc_test.cpp
  dbc_parser_test.cpp
  dbc_errors_test.cpp
  codec_test.cpp
  e2e_test.cpp
  candump_test.cpp
  candump_decode_test.cpp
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
