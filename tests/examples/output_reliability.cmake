# Reliability CLI cases: output (included from CMakeLists.txt; FDEM, CASE, OUT are set there).
