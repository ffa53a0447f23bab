cmake_minimum_required(VERSION 3.25)
project(capstan VERSION 0.1.0 LANGUAGES CXX)

# Capstan: force-based semantic graph and contact estimation for dual-arm
# cable manipulation. Layers (DESIGN.md): engine <- eval <- runner <- sim <- widgets <- ui <- app.

option(CAPSTAN_BUILD_GUI "Build the Qt6 console (ui/, widgets/)" ON)
option(CAPSTAN_BUILD_TESTS "Build the GoogleTest suites" ON)
option(CAPSTAN_BUILD_BENCH "Build the Google Benchmark binary" ON)
option(CAPSTAN_SANITIZE "Build with AddressSanitizer and UBSan" OFF)
option(CAPSTAN_FUZZ "Build the libFuzzer targets in fuzz/ (clang)" OFF)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

include(cmake/CapstanWarnings.cmake)

if(CAPSTAN_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "CAPSTAN_FUZZ needs clang (CXX=clang++-14)")
  endif()
  # Coverage for libFuzzer and the sanitizers in every library.
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=undefined -g)
  add_link_options(-fsanitize=address,undefined)
endif()

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(yaml-cpp REQUIRED)
find_package(urdfdom REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(ODE REQUIRED IMPORTED_TARGET ode)

# Where the binaries find resources/ when run from the build tree.
set(CAPSTAN_RESOURCE_DIR ${PROJECT_SOURCE_DIR}/resources)

add_subdirectory(engine)
add_subdirectory(eval)
add_subdirectory(runner)
add_subdirectory(sim)
if(CAPSTAN_BUILD_GUI)
  find_package(Qt6 6.4 REQUIRED COMPONENTS Core Gui Widgets OpenGL OpenGLWidgets Charts Test)
  add_subdirectory(widgets)
  add_subdirectory(ui)
endif()
if(NOT CAPSTAN_FUZZ)
  add_subdirectory(app)
else()
  add_subdirectory(fuzz)
endif()

if(CAPSTAN_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  add_subdirectory(tests)
endif()
if(CAPSTAN_BUILD_BENCH)
  find_package(benchmark REQUIRED)
  add_subdirectory(bench)
endif()
