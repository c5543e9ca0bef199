# fdem_postprocess
file(GLOB FDEM_POSTPROCESS_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(fdem_postprocess ${FDEM_POSTPROCESS_SOURCES})
target_include_directories(fdem_postprocess PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
# VTK stays private: the readers' headers expose only standard types. IOXML brings IOXMLParser
# (vtkXMLDataParser, used for .pvd files) with it. Eigen (the cone's line fits) stays private too.
target_link_libraries(fdem_postprocess
  PUBLIC fdem_common
  PRIVATE VTK::CommonCore VTK::CommonDataModel VTK::IOXML Eigen3::Eigen nlohmann_json::nlohmann_json
          fdem_warnings)
