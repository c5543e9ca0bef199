# fdem_solver: the explicit FEM-DEM solver: state arrays, kernels (elements, contact), the step
# loop, and the reader of the mesher's .msh.
file(GLOB_RECURSE FDEM_SOLVER_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(fdem_solver ${FDEM_SOLVER_SOURCES})
target_include_directories(fdem_solver PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
# gmsh reads the mesher's .msh (mesh_reader.cpp); OpenMP runs the kernels (and is how the reader
# gives back the thread count gmsh resets).
target_link_libraries(fdem_solver PUBLIC fdem_common OpenMP::OpenMP_CXX
                                  PRIVATE Gmsh::Gmsh Eigen3::Eigen VTK::CommonCore VTK::CommonDataModel VTK::IOXML
                                          nlohmann_json::nlohmann_json fdem_warnings)
