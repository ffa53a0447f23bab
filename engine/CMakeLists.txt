# capstan::engine — the Qt-free, ODE-free core: model, estimation, control,
# primitives, pipeline, backend interface, io. Links Eigen, yaml-cpp and
# urdfdom's model parser (plain C++, needed for the robot's kinematics).
file(GLOB CAPSTAN_ENGINE_SOURCES CONFIGURE_DEPENDS
  ${CMAKE_CURRENT_SOURCE_DIR}/core/*.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/config/*.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/record/*.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/model/*.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/estimation/*.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/control/*.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/backend/*.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/primitives/*.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/pipeline/*.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/io/*.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/run/*.cpp)
add_library(capstan_engine STATIC ${CAPSTAN_ENGINE_SOURCES})
add_library(capstan::engine ALIAS capstan_engine)
target_include_directories(capstan_engine PUBLIC ${PROJECT_SOURCE_DIR})
# zstd (Debian's libzstd-dev) compresses the MCAP run logs' chunks.
find_package(PkgConfig REQUIRED)
pkg_check_modules(ZSTD REQUIRED IMPORTED_TARGET libzstd)
target_link_libraries(capstan_engine
  PUBLIC Eigen3::Eigen yaml-cpp urdfdom::urdfdom_model
  PRIVATE capstan::warnings PkgConfig::ZSTD)
target_compile_definitions(capstan_engine PUBLIC
  CAPSTAN_RESOURCE_DIR="${CAPSTAN_RESOURCE_DIR}" CAPSTAN_VERSION="${PROJECT_VERSION}")

# capstan::hardware — the real cell: ABB EGM and ATI Net F/T over POSIX UDP
# sockets, with our own wire codecs (no Qt, no generated code).
find_package(Threads REQUIRED)
file(GLOB CAPSTAN_HARDWARE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/hardware/*.cpp)
add_library(capstan_hardware STATIC ${CAPSTAN_HARDWARE_SOURCES})
add_library(capstan::hardware ALIAS capstan_hardware)
target_link_libraries(capstan_hardware PUBLIC capstan::engine Threads::Threads PRIVATE capstan::warnings)
