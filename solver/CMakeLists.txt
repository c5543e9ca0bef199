# fdem_solver: the explicit FEM-DEM solver: state arrays, kernels (elements, contact), the step
# loop, and the reader of the mesher's .msh.
file(GLOB_RECURSE FDEM_SOLVER_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(fdem_solver ${FDEM_SOLVER_SOURCES})
target_include_directories(fdem_solver PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
# OpenMP runs the kernels. The .msh reader is fdem's own (msh_parser.cpp): gmsh is not linked.
target_link_libraries(fdem_solver PUBLIC fdem_common OpenMP::OpenMP_CXX
                                  PRIVATE Eigen3::Eigen VTK::CommonCore VTK::CommonDataModel VTK::IOXML
                                          nlohmann_json::nlohmann_json fdem_warnings)
