# tools/with-vcan: runs a command with virtual CAN interfaces up, on the host
# kernel or, where it has no CAN, inside User-Mode Linux. These tests force the
# UML path (LAUV_WITH_VCAN_FORCE_UML=1) so they test the same thing everywhere;
# the host path is tested inside UML, whose kernel has CAN. On an idle 2-CPU
# machine a UML run takes ~2.7 s and the set ~35 s (~19 s with ctest -j2); a
# loaded machine slows UML a lot (~55 s with -j2 at a load of 7).
set(with_vcan ${PROJECT_SOURCE_DIR}/tools/with-vcan)
set(here ${CMAKE_CURRENT_SOURCE_DIR})

add_test(NAME vcan_uml_candump_roundtrip
  COMMAND ${with_vcan} -i vcan0 -i vcan1 -- ${here}/candump_roundtrip.sh)
add_test(NAME vcan_uml_exit_status_live_output COMMAND ${here}/exit_status_live.sh ${with_vcan})
add_test(NAME vcan_uml_output_args_env COMMAND ${here}/io_roundtrip.sh ${with_vcan})
add_test(NAME vcan_uml_nested_host_path
  COMMAND ${with_vcan} -i vcan0 -- ${here}/nested_host_path.sh ${with_vcan})
add_test(NAME vcan_uml_timeout_sigterm COMMAND ${here}/uml_failures.sh ${with_vcan})
add_test(NAME vcan_usage_errors COMMAND ${here}/usage_errors.sh ${with_vcan})

set_tests_properties(
  vcan_uml_candump_roundtrip vcan_uml_exit_status_live_output vcan_uml_output_args_env
  vcan_uml_nested_host_path vcan_uml_timeout_sigterm vcan_usage_errors
  PROPERTIES TIMEOUT 120 LABELS vcan ENVIRONMENT LAUV_WITH_VCAN_FORCE_UML=1)
