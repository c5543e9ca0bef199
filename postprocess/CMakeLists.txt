# fdem_postprocess
file(GLOB FDEM_POSTPROCESS_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(fdem_postprocess ${FDEM_POSTPROCESS_SOURCES})
target_include_directories(fdem_postprocess PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
# VTK stays private: the readers' headers expose only standard types. IOXML brings IOXMLParser
# (vtkXMLDataParser, used for .pvd files) with it. Eigen (the cone's line fits) stays private too.
# The pictures (pictures.cpp, headless_display.cpp) render with VTK through X, privately too.
target_link_libraries(fdem_postprocess
  PUBLIC fdem_common
  PRIVATE VTK::CommonCore VTK::CommonDataModel VTK::IOCore VTK::IOXML Eigen3::Eigen nlohmann_json::nlohmann_json fdem_warnings
          VTK::IOImage VTK::RenderingCore VTK::RenderingOpenGL2 VTK::RenderingFreeType
          VTK::RenderingAnnotation VTK::InteractionStyle VTK::ChartsCore VTK::RenderingContext2D
          VTK::RenderingContextOpenGL2 VTK::ViewsContext2D X11::X11)
# Registers the OpenGL, FreeType and context-2D implementations of VTK's abstract classes
# (without it vtkRenderWindow::New() has no implementation and rendering segfaults). The
# registration is compiled into pictures.cpp, so every program that calls it gets it.
vtk_module_autoinit(TARGETS fdem_postprocess
  MODULES VTK::RenderingOpenGL2 VTK::RenderingFreeType VTK::RenderingContextOpenGL2
          VTK::InteractionStyle VTK::RenderingContext2D VTK::RenderingCore)
