# The bridge measures itself (issue 6): the step timing recorder, and `lauv-hil run`'s
# timing files, status line, `timing` control command and --rt.
lauv_test(timing_tests step_timing_recorder_test.cpp run_timing_test.cpp)
target_link_libraries(timing_tests PRIVATE lauv_bridge_runtime)
add_dependencies(timing_tests lauv-hil)
