# fdem_common: units, errors, input tables and readers, the scene model, logging, staged outputs.
file(GLOB FDEM_COMMON_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(fdem_common ${FDEM_COMMON_SOURCES})
target_include_directories(fdem_common PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(fdem_common PUBLIC yaml-cpp spdlog::spdlog fmt::fmt PRIVATE fdem_warnings)
target_compile_definitions(fdem_common PUBLIC FDEM_VERSION="${PROJECT_VERSION}")
