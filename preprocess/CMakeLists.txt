# fdem_preprocess: laminate geometry and meshing with gmsh, CGAL checks, mesh report and preview.
file(GLOB FDEM_PREPROCESS_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(fdem_preprocess ${FDEM_PREPROCESS_SOURCES})
target_include_directories(fdem_preprocess PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(fdem_preprocess
  PUBLIC fdem_common nlohmann_json::nlohmann_json
  PRIVATE Gmsh::Gmsh CGAL::CGAL VTK::CommonCore VTK::CommonDataModel VTK::IOXML OpenMP::OpenMP_CXX
          fdem_warnings)
