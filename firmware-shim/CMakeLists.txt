# firmware-shim: device twins, transport-agnostic state machines on the virtual clock.
# Serial twins: one or two files per device in serial/ (picked up as they are added).
option(LAUV_SERIAL_TWINS "Build the serial device twins" ON)
set(LAUV_SERIAL_TWIN_SOURCES)
if(LAUV_SERIAL_TWINS)
  file(GLOB LAUV_SERIAL_TWIN_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/serial/*.cpp)
endif()
add_library(lauv_firmware_shim STATIC
  can/can_twin.cpp
  can/motor_controller_twin.cpp
  can/servo_controller_twin.cpp
  can/sensor_twins.cpp
  can/lbl_modem_twin.cpp
  ${LAUV_SERIAL_TWIN_SOURCES}
)
target_include_directories(lauv_firmware_shim PUBLIC ${CMAKE_CURRENT_SOURCE_DIR} ${CMAKE_CURRENT_SOURCE_DIR}/can ${CMAKE_CURRENT_SOURCE_DIR}/serial)
target_link_libraries(lauv_firmware_shim PUBLIC lauv_sim_core lauv_can_defs fmt::fmt)
