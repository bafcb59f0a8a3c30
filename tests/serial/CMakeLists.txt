# Serial twin tests: each device group registers its tests in its own *.cmake file here.
file(GLOB LAUV_SERIAL_TEST_CMAKE CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cmake)
if(NOT LAUV_SERIAL_TWINS)
  set(LAUV_SERIAL_TEST_CMAKE)
endif()
foreach(f ${LAUV_SERIAL_TEST_CMAKE})
  include(${f})
endforeach()
