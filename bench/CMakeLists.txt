# capstan-bench: Google Benchmark timings with the bars the issues name.
file(GLOB CAPSTAN_BENCH_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_executable(capstan-bench ${CAPSTAN_BENCH_SOURCES})
target_link_libraries(capstan-bench PRIVATE capstan::engine capstan::hardware capstan::sim benchmark::benchmark capstan::warnings)
