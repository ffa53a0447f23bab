# capstan::eval — scoring against the ground truth: reads Snapshots and the
# backend's truth; the engine never sees it. No ODE, no Qt.
file(GLOB CAPSTAN_EVAL_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(capstan_eval STATIC ${CAPSTAN_EVAL_SOURCES})
add_library(capstan::eval ALIAS capstan_eval)
target_link_libraries(capstan_eval PUBLIC capstan::engine PRIVATE capstan::warnings)
