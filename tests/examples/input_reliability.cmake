# Reliability CLI cases: input (included from CMakeLists.txt; FDEM, CASE, OUT are set there).
