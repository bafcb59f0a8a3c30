# lauv-candump-decode: candump -l logs decoded with a DBC (tools/candump-decode/main.cpp); the
# lines are read by can-defs/candump.h.
add_library(lauv_candump_decode STATIC frame_reporter.cpp)
target_include_directories(lauv_candump_decode PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(lauv_candump_decode PUBLIC lauv_can_defs fmt::fmt)

add_executable(lauv-candump-decode main.cpp)
target_link_libraries(lauv-candump-decode PRIVATE lauv_candump_decode lauv_data_paths lauv_version CLI11::CLI11)
