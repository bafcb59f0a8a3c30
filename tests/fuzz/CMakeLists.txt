# libFuzzer targets (clang only: configure with -DLAUV_FUZZ=ON, CC=clang CXX=clang++, in a
# build directory of its own; tools/fuzz does all of it). The whole tree is compiled with
# -fsanitize=fuzzer-no-link,address,undefined there (see the top CMakeLists.txt), so coverage
# reaches into the libraries; each target links libFuzzer's main.
set(LAUV_FUZZ_TARGETS "")
function(lauv_fuzz_target name)
  add_executable(${name} ${name}.cpp)
  target_link_options(${name} PRIVATE -fsanitize=fuzzer)
  target_compile_definitions(${name} PRIVATE LAUV_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  target_link_libraries(${name} PRIVATE ${ARGN})
  set(LAUV_FUZZ_TARGETS ${LAUV_FUZZ_TARGETS} ${name} PARENT_SCOPE)
endfunction()

lauv_fuzz_target(fuzz_dbc lauv_can_defs)
lauv_fuzz_target(fuzz_candump_line lauv_candump_decode lauv_bridge_analysis)
lauv_fuzz_target(fuzz_serial_twins lauv_bridge_runtime)
target_include_directories(fuzz_serial_twins PRIVATE ${PROJECT_SOURCE_DIR}/tests/support)
lauv_fuzz_target(fuzz_control_protocol lauv_bridge_control)
lauv_fuzz_target(fuzz_scenario lauv_bridge_runtime)
lauv_fuzz_target(fuzz_config lauv_bridge_config)
lauv_fuzz_target(fuzz_campaign lauv_bridge_campaign)

add_custom_target(lauv_fuzz_all DEPENDS ${LAUV_FUZZ_TARGETS})
