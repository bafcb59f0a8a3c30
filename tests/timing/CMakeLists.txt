# The bridge measures itself: the step timing recorder, and `lauv-hil run`'s
# timing files, status line, `timing` control command and --rt.
lauv_test(timing_tests step_timing_recorder_test.cpp run_timing_test.cpp)
target_link_libraries(timing_tests PRIVATE lauv_bridge_runtime)
add_dependencies(timing_tests lauv-hil)

# tools/rt-report's smoke test: a 3-s serial phase (host), a well-formed report with counts.
lauv_realtime_test(rt_report_tests rt_report_test.cpp)
add_dependencies(rt_report_tests lauv-hil lauv-rt-probe)
