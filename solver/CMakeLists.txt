# fdem_solver
file(GLOB FDEM_SOLVER_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(fdem_solver ${FDEM_SOLVER_SOURCES})
target_include_directories(fdem_solver PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
# gmsh reads the mesher's .msh (mesh_reader.cpp); OpenMP is also how the reader gives back the
# thread count gmsh resets.
target_link_libraries(fdem_solver PUBLIC fdem_common PRIVATE Gmsh::Gmsh OpenMP::OpenMP_CXX fdem_warnings)
