# fdem_postprocess
file(GLOB FDEM_POSTPROCESS_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(fdem_postprocess ${FDEM_POSTPROCESS_SOURCES})
target_include_directories(fdem_postprocess PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(fdem_postprocess PUBLIC fdem_common PRIVATE fdem_warnings)
