# capstan::runner — backend-agnostic runs: the whole pipeline once on any
# backend (simulated cell, real robot, replay) through the one run driver,
# with its log, scoring (where the backend has a truth) and summary. No ODE,
# no Qt: the hardware and replay runs link this, not capstan::sim.
file(GLOB CAPSTAN_RUNNER_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(capstan_runner STATIC ${CAPSTAN_RUNNER_SOURCES})
add_library(capstan::runner ALIAS capstan_runner)
target_link_libraries(capstan_runner PUBLIC capstan::engine capstan::eval PRIVATE capstan::warnings)
