# capstan::sim — the simulated cell (ODE, double precision). No Qt.
file(GLOB CAPSTAN_SIM_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(capstan_sim STATIC ${CAPSTAN_SIM_SOURCES})
add_library(capstan::sim ALIAS capstan_sim)
target_link_libraries(capstan_sim PUBLIC capstan::engine capstan::runner PkgConfig::ODE PRIVATE capstan::warnings)
