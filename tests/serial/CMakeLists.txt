# Serial twin tests: each device group registers its tests in its own *.cmake file here.
file(GLOB LAUV_SERIAL_TEST_CMAKE CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cmake)
foreach(f ${LAUV_SERIAL_TEST_CMAKE})
  include(${f})
endforeach()
