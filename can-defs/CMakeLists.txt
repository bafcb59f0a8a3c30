# can-defs: the LAUV CAN bus as a DBC (lauv.dbc), the codec that loads it at run time, the
# candump -l line format every log, reader and tool shares, and a frame's exact bits on the wire.
add_library(lauv_can_defs STATIC
  dbc.cpp
  dbc_tokenizer.cpp
  dbc_parser.cpp
  codec.cpp
  e2e.cpp
  candump.cpp
  frame_bits.cpp
)
target_include_directories(lauv_can_defs PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(lauv_can_defs PRIVATE fmt::fmt)

if(LAUV_BUILD_BENCHMARKS)
  find_package(benchmark REQUIRED)
  add_executable(lauv-bench-can-codec ${PROJECT_SOURCE_DIR}/tools/bench/can_codec_bench.cpp)
  target_compile_definitions(lauv-bench-can-codec PRIVATE LAUV_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  target_link_libraries(lauv-bench-can-codec PRIVATE lauv_can_defs benchmark::benchmark)
endif()
