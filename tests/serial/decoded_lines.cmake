# Decoded event lines of all six serial twins (what each understood and answered).
lauv_test(serial_decoded_lines_tests ${CMAKE_CURRENT_LIST_DIR}/decoded_lines_test.cpp)
target_link_libraries(serial_decoded_lines_tests PRIVATE lauv_firmware_shim lauv_bridge_runtime)
