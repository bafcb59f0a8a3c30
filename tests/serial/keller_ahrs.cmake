# Keller depth sensor and MicroStrain 3DM-GX3 AHRS twins.
lauv_test(keller_twin_tests
  ${CMAKE_CURRENT_LIST_DIR}/keller_protocol_test.cpp
  ${CMAKE_CURRENT_LIST_DIR}/keller_physics_test.cpp
  ${CMAKE_CURRENT_LIST_DIR}/keller_capture_test.cpp)
target_link_libraries(keller_twin_tests PRIVATE lauv_firmware_shim)
target_include_directories(keller_twin_tests PRIVATE ${CMAKE_CURRENT_LIST_DIR})

lauv_test(gx3_twin_tests
  ${CMAKE_CURRENT_LIST_DIR}/gx3_protocol_test.cpp
  ${CMAKE_CURRENT_LIST_DIR}/gx3_physics_test.cpp
  ${CMAKE_CURRENT_LIST_DIR}/gx3_capture_test.cpp)
target_link_libraries(gx3_twin_tests PRIVATE lauv_firmware_shim)
target_include_directories(gx3_twin_tests PRIVATE ${CMAKE_CURRENT_LIST_DIR})
