# capstan::widgets — reusable views: the 3D scene (OpenSceneGraph in a
# QOpenGLWidget) and time-series plots (Qt Charts). They take plain values
# and know nothing of ODE or the engine.
find_package(OpenSceneGraph 3.6 REQUIRED COMPONENTS osgViewer osgGA osgUtil osgDB)
find_package(OpenGL REQUIRED COMPONENTS OpenGL EGL)
set(CMAKE_AUTOMOC ON)
add_library(capstan_widgets STATIC scene_view.cpp scene_graph.cpp offscreen_renderer.cpp time_series_plot.cpp scene_overlay.cpp scene_overlay.h scene_data.h scene_graph.h offscreen_renderer.h scene_view.h time_series_plot.h)
add_library(capstan::widgets ALIAS capstan_widgets)
target_include_directories(capstan_widgets PUBLIC ${PROJECT_SOURCE_DIR} PRIVATE ${OPENSCENEGRAPH_INCLUDE_DIRS})
target_link_libraries(capstan_widgets
  PUBLIC Qt6::Widgets Qt6::OpenGLWidgets Qt6::Charts Eigen3::Eigen
  PRIVATE ${OPENSCENEGRAPH_LIBRARIES} OpenGL::GL OpenGL::EGL capstan::warnings)
