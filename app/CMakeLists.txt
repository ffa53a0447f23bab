# capstan-run: the headless runner (demo, scripts, eval). No Qt.
add_executable(capstan-run capstan_run.cpp eval_commands.cpp hw_check.cpp hw_calibrate.cpp rt_check.cpp cell_scene.cpp)
find_package(Threads REQUIRED)
target_link_libraries(capstan-run PRIVATE capstan::engine capstan::hardware capstan::sim Threads::Threads capstan::warnings)
if(CAPSTAN_BUILD_GUI)
  # With the GUI built, capstan-run also draws each run's error plot (PNG)
  # with the console's plotting code, offscreen.
  target_sources(capstan-run PRIVATE run_plots.cpp)
  target_link_libraries(capstan-run PRIVATE capstan::widgets capstan::ui)
  target_compile_definitions(capstan-run PRIVATE CAPSTAN_WITH_PLOTS=1)
  # capstan-run's main file as CAPSTAN_BUILD_GUI=OFF compiles it (no plots):
  # built here too, so a GUI build sees a break of the headless one (an
  # include once sat inside the plots' #ifdef and only OFF builds failed).
  add_library(capstan-run-headless-check OBJECT capstan_run.cpp)
  target_link_libraries(capstan-run-headless-check PRIVATE capstan::engine capstan::hardware capstan::sim capstan::warnings)
endif()

if(CAPSTAN_BUILD_GUI)
  set(CMAKE_AUTOMOC ON)
  add_executable(capstan-console capstan_console.cpp engine_runner.cpp engine_runner.h cell_scene.cpp cell_editor.cpp cell_editor.h)
  target_link_libraries(capstan-console PRIVATE capstan::ui capstan::sim capstan::hardware Threads::Threads capstan::warnings)
endif()
