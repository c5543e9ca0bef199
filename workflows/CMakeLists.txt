# fdem_workflows: the `fdem` command-line tool and its subcommands; the only place stages meet.
file(GLOB FDEM_WORKFLOWS_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
list(REMOVE_ITEM FDEM_WORKFLOWS_SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/src/main.cpp)
add_library(fdem_workflows ${FDEM_WORKFLOWS_SOURCES})
target_include_directories(fdem_workflows PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(fdem_workflows PUBLIC fdem_common fdem_preprocess fdem_solver fdem_postprocess
                                     PRIVATE CLI11::CLI11 fdem_warnings)
add_executable(fdem ${CMAKE_CURRENT_SOURCE_DIR}/src/main.cpp)
target_link_libraries(fdem PRIVATE fdem_workflows fdem_warnings)
