# capstan::ui — the operator console's main window and panels. Talks to the
# engine through ConsoleBridge (implemented in app/).
set(CMAKE_AUTOMOC ON)
add_library(capstan_ui STATIC main_window.cpp console_bridge.cpp console_scene.cpp main_window.h console_bridge.h console_scene.h)
add_library(capstan::ui ALIAS capstan_ui)
target_include_directories(capstan_ui PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(capstan_ui PUBLIC capstan::widgets Qt6::Widgets PRIVATE capstan::warnings)
