# tools/onboard-demo: a stand-in for the vehicle's on-board software. It knows only SocketCAN
# and the DBC codec (no sim-core, no bridge code), so it talks to `lauv-hil run` exactly as
# the real vehicle computer would.
add_library(lauv_onboard_controller STATIC controller.cpp)
target_include_directories(lauv_onboard_controller PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})

add_executable(lauv-onboard-demo main.cpp can_link.cpp)
target_link_libraries(lauv-onboard-demo PRIVATE lauv_onboard_controller lauv_can_defs lauv_version lauv_data_paths CLI11::CLI11 fmt::fmt
  nlohmann_json::nlohmann_json)
