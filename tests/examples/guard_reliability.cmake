# Reliability CLI cases: guard (included from CMakeLists.txt; FDEM, CASE, OUT are set there).
